//! The rules of the advancing front: which step an interior angle asks for, the corner
//! rule's decisions, and what a step reports.

/// Largest interior angle, in degrees, that the front closes with one triangle.
pub const ONE_TRIANGLE_MAX_DEGREES: f64 = 75.0;
/// Smallest interior angle, in degrees, that gets three triangles and two new points.
pub const THREE_TRIANGLES_MIN_DEGREES: f64 = 135.0;
/// A new point closer than this fraction of the edge length to a front point merges into it.
pub const MERGE_FRACTION: f64 = 0.25;

/// What the AFM does at a front vertex, by its interior angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FrontRule {
    /// θ ≤ 75°: connect the two neighbours; one triangle, no new point.
    OneTriangle,
    /// 75° < θ < 135°: one new point on the bisector; two triangles.
    TwoTriangles,
    /// θ ≥ 135°: two new points on the trisectors; three triangles.
    ThreeTriangles,
}

impl FrontRule {
    /// Number of points the rule creates.
    pub fn new_points(self) -> usize {
        match self {
            FrontRule::OneTriangle => 0,
            FrontRule::TwoTriangles => 1,
            FrontRule::ThreeTriangles => 2,
        }
    }
    /// Number of triangles the rule creates.
    pub fn triangles(self) -> usize {
        self.new_points() + 1
    }
}

/// The AFM rule for a front vertex with interior angle `theta` (radians).
///
/// ```
/// use holefill::fill::afm::{front_step_rule, FrontRule};
/// assert_eq!(front_step_rule(60f64.to_radians()), FrontRule::OneTriangle);
/// assert_eq!(front_step_rule(100f64.to_radians()), FrontRule::TwoTriangles);
/// assert_eq!(front_step_rule(150f64.to_radians()), FrontRule::ThreeTriangles);
/// ```
pub fn front_step_rule(theta: f64) -> FrontRule {
    let degrees = theta.to_degrees();
    if degrees <= ONE_TRIANGLE_MAX_DEGREES {
        FrontRule::OneTriangle
    } else if degrees < THREE_TRIANGLES_MIN_DEGREES {
        FrontRule::TwoTriangles
    } else {
        FrontRule::ThreeTriangles
    }
}

/// Parameters of an [`AdvancingFront`](crate::fill::afm::AdvancingFront).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontOptions {
    /// Target edge length L: new points lie at this distance from the vertex they grow
    /// from, and the merge threshold is `MERGE_FRACTION · L`.
    pub edge_length: f64,
    /// Apply the EAFM corner rule ([`CornerChoice`]) to the points the AFM rules create.
    pub corner_enhancement: bool,
}

/// How a step was built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Applied {
    /// The rule selected by the angle, or a smaller one when its triangles were invalid.
    Rule(FrontRule),
    /// Every rule was invalid; the vertex was connected to another point of its front
    /// (two triangles through that point, splitting the front).
    Bridge,
    /// Every rule and bridge was invalid; the vertex was closed with one triangle checked
    /// only in the check plane and without the smallest-angle limit (a simple polygon
    /// always has such an ear, so a front that stays simple in that plane can advance).
    Ear,
    /// A front of three vertices became its final triangle.
    Close,
}

/// What the EAFM corner rule decided for one point created by an AFM rule.
///
/// The rule as implemented here. Let PT be a point an AFM rule creates at vertex C, L the
/// edge length, r = ¼ L the merge threshold and ρ = ½ L ([`CORNER_FRACTION`](crate::fill::afm::CORNER_FRACTION)) the corner
/// reach; the *active points* are the vertices of C's front (points not yet surrounded by
/// triangles, so still usable). The rule applies only where AFM would create PT as it is
/// (no active point within r of PT) and PT lies **near a corner**, defined as: some front
/// edge that does not touch C passes within ρ of PT. Away from corners the nearest such
/// edge is about L from PT or farther; it comes this close where the front turns back
/// towards C — a sharp corner of the hole, a notch, or two parts of the front meeting —
/// which is where plain AFM leaves a point stranded half an edge from the front (a sliver
/// wedge later) or has to fall back to a single triangle across the gap. The nearest such
/// edge is the *nearest active pair* (A, B) and M its midpoint; PT *bisects* the pair when
/// its foot on the line AB falls strictly inside the segment.
///
/// 1. PT bisects (A, B) and an unused active point (any vertex of C's front but C) lies
///    within ρ of PT: the nearest one is taken instead of PT
///    ([`CornerChoice::ActivePoint`] with `bisecting`).
/// 2. PT bisects (A, B) and no active point lies within ρ of PT: of PT and M, the one
///    farther from its nearest active point becomes NP. M is inserted into the edge,
///    splitting the patch triangle behind it ([`CornerChoice::Midpoint`]); an edge of the
///    hole's own loop is never split, so there PT stays ([`CornerChoice::Kept`]).
/// 3. PT does not bisect (A, B): its nearest point on the pair is an end, which (or any
///    nearer active point) is taken when within ρ ([`CornerChoice::ActivePoint`] without
///    `bisecting`), else PT stays ([`CornerChoice::Kept`]).
///
/// A step built from the rule's points passes the same checks as any other; when it fails
/// them, the plain AFM points of the same rule are tried before a smaller rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CornerChoice {
    /// An existing front point was taken instead of PT; `bisecting` tells whether PT
    /// bisected the nearest active pair (case 1) or not (case 3).
    ActivePoint {
        /// The point taken (its id).
        point: u32,
        /// Whether PT bisected the nearest active pair.
        bisecting: bool,
    },
    /// The midpoint of the nearest active pair `(a, b)` (point ids) was taken.
    Midpoint(u32, u32),
    /// PT was kept.
    Kept,
}

/// What one [`AdvancingFront::step`](crate::fill::afm::AdvancingFront::step) did.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport {
    /// The point the step advanced from (C); for [`Applied::Close`] the first corner.
    pub vertex: u32,
    /// Interior angle at that point, radians.
    pub angle: f64,
    /// The rule the angle selects.
    pub rule: FrontRule,
    /// What was built.
    pub applied: Applied,
    /// Points the step created.
    pub new_points: Vec<u32>,
    /// Existing front points the step's new points were merged into.
    pub merged: Vec<u32>,
    /// The corner rule's decisions, one per point it was asked about (EAFM only).
    pub corner: Vec<CornerChoice>,
    /// Triangles the step added, closing triangles of small fronts included.
    pub triangles: usize,
    /// Whether the step split a front into two.
    pub split: bool,
}
