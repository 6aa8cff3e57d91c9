//! The advancing front on a 2-D polygon: the planar geometry and its driver, for the
//! planar workflow.

use glam::{DVec2, DVec3};

use super::front::AdvancingFront;
use super::geometry::{FrontGeometry, TangentFrame};
use super::rules::FrontOptions;
use crate::geometry::is_simple_polygon;
use crate::patch::Declined;

/// The plane z = 0, seen from +Z (`counter_clockwise`) or from −Z: every tangent plane is
/// the plane itself and every point stays in it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlanarGeometry {
    /// Whether the front winds counter-clockwise seen from +Z (the patch faces +Z).
    pub counter_clockwise: bool,
}

impl FrontGeometry for PlanarGeometry {
    fn tangent_frame(&self, origin: DVec3, _normal: DVec3) -> TangentFrame {
        if self.counter_clockwise {
            TangentFrame {
                origin,
                u: DVec3::X,
                v: DVec3::Y,
                normal: DVec3::Z,
            }
        } else {
            TangentFrame {
                origin,
                u: DVec3::Y,
                v: DVec3::X,
                normal: DVec3::NEG_Z,
            }
        }
    }
    fn lift(&self, frame: &TangentFrame, uv: DVec2) -> DVec3 {
        let p = frame.origin + frame.u * uv.x + frame.v * uv.y;
        DVec3::new(p.x, p.y, 0.0)
    }
    fn new_point_normal(&self, frame: &TangentFrame, _front_direction: DVec3) -> DVec3 {
        frame.normal
    }
}

/// Fills the planar polygon `boundary` with the advancing front: the 2-D face of the same
/// rules, for the planar workflow.
///
/// `edge_length` is the target edge length L. The output's first `boundary.len()` points
/// are the boundary, in order; the triangles follow the boundary's order (counter-clockwise
/// for a counter-clockwise boundary).
///
/// ```
/// use holefill::fill::afm::advancing_front_planar;
/// let square = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];
/// let (points, triangles) = advancing_front_planar(&square, 1.0, false).unwrap();
/// let area: f64 = triangles.iter().map(|t| {
///     let [a, b, c] = t.map(|i| points[i as usize]);
///     0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
/// }).sum();
/// assert!((area - 16.0).abs() < 1e-9);
/// ```
#[allow(clippy::type_complexity)] // the planar workflow's (points, triangles) pair
pub fn advancing_front_planar(
    boundary: &[[f64; 2]],
    edge_length: f64,
    corner_enhancement: bool,
) -> Result<(Vec<[f64; 2]>, Vec<[u32; 3]>), Declined> {
    let front = planar_front(boundary, edge_length, corner_enhancement)?;
    let (points, triangles) = front.run()?;
    Ok((points.iter().map(|p| [p.x, p.y]).collect(), triangles))
}

/// The [`AdvancingFront`] that [`advancing_front_planar`] runs, for stepping through the
/// rules one at a time. Declines a boundary that is not a simple polygon.
pub fn planar_front(
    boundary: &[[f64; 2]],
    edge_length: f64,
    corner_enhancement: bool,
) -> Result<AdvancingFront<PlanarGeometry>, Declined> {
    let points: Vec<DVec3> = boundary
        .iter()
        .map(|p| DVec3::new(p[0], p[1], 0.0))
        .collect();
    let n = points.len();
    let finite = points.iter().all(|p| p.is_finite());
    let polygon: Vec<DVec2> = points.iter().map(|p| p.truncate()).collect();
    if n >= 3 && finite && !is_simple_polygon(&polygon) {
        return Err(Declined::new(
            "the boundary is not a simple polygon (it touches or crosses itself)",
        ));
    }
    let twice_area: f64 = (0..n)
        .map(|i| {
            points[i]
                .truncate()
                .perp_dot(points[(i + 1) % n].truncate())
        })
        .sum();
    let counter_clockwise = twice_area >= 0.0;
    let normal = if counter_clockwise {
        DVec3::Z
    } else {
        DVec3::NEG_Z
    };
    let options = FrontOptions {
        edge_length,
        corner_enhancement,
    };
    AdvancingFront::new(
        PlanarGeometry { counter_clockwise },
        points,
        vec![normal; n],
        0.5 * twice_area,
        options,
    )
}
