//! What [`fill_holes`](super::fill_holes) is asked and what it answers: the methods
//! ([`FillMethod`]), the options ([`FillOptions`]) and the report of every hole
//! ([`FillReport`], [`HoleReport`]).

use serde::ser::{SerializeStruct, Serializer};
use serde::Serialize;

use crate::clean::CleanReport;
use crate::fair::Fairing;

/// The fill methods; `Auto` chooses one per hole.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum FillMethod {
    /// Constrained Delaunay triangulation of the loop projected on its plane.
    Cdt,
    /// Recursive splitting of a non-planar loop into planar ones (water-tight paper).
    Split,
    /// Advancing front mesh with the 75°/135° rules.
    Afm,
    /// Advancing front with the corner enhancement.
    Eafm,
    /// Minimum-weight triangulation (area and dihedral angle).
    MinWeight,
    /// Choose per hole.
    #[default]
    Auto,
}

impl FillMethod {
    /// Every method, `Auto` last.
    pub const ALL: [FillMethod; 6] = [
        FillMethod::Cdt,
        FillMethod::Split,
        FillMethod::Afm,
        FillMethod::Eafm,
        FillMethod::MinWeight,
        FillMethod::Auto,
    ];

    /// Lower-case name, as used by the CLI, Python and reports.
    ///
    /// ```
    /// use holefill::FillMethod;
    /// assert_eq!(FillMethod::MinWeight.name(), "minweight");
    /// assert_eq!(FillMethod::from_name("cdt"), Some(FillMethod::Cdt));
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            FillMethod::Cdt => "cdt",
            FillMethod::Split => "split",
            FillMethod::Afm => "afm",
            FillMethod::Eafm => "eafm",
            FillMethod::MinWeight => "minweight",
            FillMethod::Auto => "auto",
        }
    }
    /// The method with this [`FillMethod::name`].
    pub fn from_name(name: &str) -> Option<FillMethod> {
        FillMethod::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// A method serialises as its [`FillMethod::name`].
impl Serialize for FillMethod {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}


/// What [`fill_holes`](crate::fill_holes) fills and how.
#[derive(Debug, Clone, PartialEq)]
pub struct FillOptions {
    /// The method for every hole; `Auto` chooses per hole and falls back to the others.
    pub method: FillMethod,
    /// Leave holes with more boundary edges than this open.
    pub max_hole_edges: Option<usize>,
    /// Leave holes whose diameter (largest distance between two loop vertices) exceeds
    /// this open.
    pub max_hole_diameter: Option<f64>,
    /// Leave the outer border of each component open ([`Hole::is_outer_border`](crate::Hole::is_outer_border)).
    pub keep_borders: bool,
    /// Fill only the holes with these indices (in [`detect_holes`](crate::detect_holes) order); `None`: all.
    pub holes: Option<Vec<usize>>,
    /// Number of worker threads; `None`: rayon's global pool. The output does not depend
    /// on it.
    pub threads: Option<usize>,
    /// Fairing of each patch's new vertices ([`crate::fair::fair_patch`]).
    pub fairing: Fairing,
    /// Refine each patch to the density of the mesh around its hole
    /// ([`crate::refine::refine_patch`]).
    pub refine: bool,
    /// Target edge length of refinement relative to the ring's mean edge length.
    pub density: f64,
    /// Clean the mesh first with [`CleanOptions::non_destructive`](crate::CleanOptions::non_destructive) (weld identical
    /// positions along seams, drop degenerate and duplicate faces, orient), so that the
    /// seams of a file are not taken for holes; the result then starts with the cleaned
    /// mesh. The Python
    /// and command-line interfaces do this by default.
    pub clean_first: bool,
    /// Fill the holes whose own loop passes through the mesh ([`LOOP_PASSES_THROUGH_MESH`](crate::fill::LOOP_PASSES_THROUGH_MESH))
    /// too (the default). Every patch of such a hole intersects the faces its loop passes
    /// through (the input already intersects itself there), so its patches may cross the
    /// other parts (components) that the loop passes through and the faces of its own part
    /// that the loop passes through, and nothing else; the hole's
    /// [`HoleReport::crossing`] says so. `false` leaves those holes open with that reason.
    pub fill_pierced_loops: bool,
}

impl Default for FillOptions {
    fn default() -> Self {
        FillOptions {
            method: FillMethod::Auto,
            max_hole_edges: None,
            max_hole_diameter: None,
            keep_borders: false,
            holes: None,
            threads: None,
            fairing: Fairing::Auto,
            refine: true,
            density: 1.0,
            clean_first: false,
            fill_pierced_loops: true,
        }
    }
}

/// What happened to one hole.
#[derive(Debug, Clone, PartialEq)]
pub enum HoleStatus {
    /// A patch closes it.
    Filled,
    /// No method filled it cleanly.
    LeftOpen {
        /// The reason of the last try.
        reason: String,
    },
    /// The options excluded it.
    Excluded {
        /// Which option, and why.
        reason: String,
    },
}

/// One method tried on a hole, and why it was not used (`None`: it was).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodAttempt {
    /// The method.
    pub method: FillMethod,
    /// Whether this was the inflated retry of the method ([`crate::fair::inflate_patch`])
    /// rather than its plain patch (serialised as `attempt`: [`MethodAttempt::kind`]).
    #[serde(rename = "attempt", serialize_with = "attempt_kind")]
    pub inflated: bool,
    /// Why its patch was not used; `None` for the one used.
    pub declined: Option<String>,
}

impl MethodAttempt {
    /// `"inflated"` or `"plain"`, as reports write it.
    pub fn kind(&self) -> &'static str {
        if self.inflated {
            "inflated"
        } else {
            "plain"
        }
    }
}

/// The report of one hole.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HoleReport {
    /// Index of the hole in [`detect_holes`](crate::detect_holes) order.
    pub index: usize,
    /// Number of edges of the loop.
    pub boundary_edges: usize,
    /// Length of the loop.
    pub perimeter: f64,
    /// The method whose patch was stitched.
    pub method: Option<FillMethod>,
    /// Every method tried, in order.
    pub tried: Vec<MethodAttempt>,
    /// Vertices the stitched patch adds.
    pub new_vertices: usize,
    /// Triangles the stitched patch adds.
    pub new_faces: usize,
    /// Wall time spent on this hole (methods and validation).
    pub seconds: f64,
    /// Serialised as the fields `status` and `reason`.
    #[serde(flatten, serialize_with = "status_and_reason")]
    pub status: HoleStatus,
    /// Whether the stitched patch was refined.
    pub refined: bool,
    /// The fairing of the stitched patch ([`Fairing::None`] where it was not faired).
    pub fairing: Fairing,
    /// Why the stitched patch is less refined or faired than the options asked for.
    pub shape_note: Option<String>,
    /// For a hole whose loop passes through the mesh, tried with
    /// [`FillOptions::fill_pierced_loops`]: where its loop passes through the mesh and what
    /// its patches were allowed to cross.
    pub crossing: Option<String>,
}

/// What [`fill_holes`](crate::fill_holes) did, hole by hole.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FillReport {
    /// One report per hole, in [`detect_holes`](crate::detect_holes) order.
    pub holes: Vec<HoleReport>,
    /// Vertices of the mesh filled.
    pub input_vertices: usize,
    /// Triangles of the mesh filled.
    pub input_faces: usize,
    /// Vertices of the output: the input's, then the patches'.
    pub output_vertices: usize,
    /// Triangles of the output: the input's, then the patches'.
    pub output_faces: usize,
    /// Wall time of the whole call.
    pub seconds: f64,
    /// What the cleaning did, with [`FillOptions::clean_first`]; the input counts above
    /// are then those of the cleaned mesh.
    pub clean: Option<CleanReport>,
}

impl FillReport {
    /// Number of holes filled.
    pub fn filled(&self) -> usize {
        self.holes
            .iter()
            .filter(|h| h.status == HoleStatus::Filled)
            .count()
    }
    /// Number of holes that no method filled cleanly.
    pub fn left_open(&self) -> usize {
        self.holes
            .iter()
            .filter(|h| matches!(h.status, HoleStatus::LeftOpen { .. }))
            .count()
    }
    /// Number of holes the options excluded.
    pub fn excluded(&self) -> usize {
        self.holes
            .iter()
            .filter(|h| matches!(h.status, HoleStatus::Excluded { .. }))
            .count()
    }

    /// The report as a JSON object (the schema of `docs/REPORTS.md`).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a report serialises")
    }
}

/// The fields, then the counts of [`FillReport::filled`], [`FillReport::left_open`] and
/// [`FillReport::excluded`].
impl Serialize for FillReport {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("FillReport", 10)?;
        s.serialize_field("input_vertices", &self.input_vertices)?;
        s.serialize_field("input_faces", &self.input_faces)?;
        s.serialize_field("output_vertices", &self.output_vertices)?;
        s.serialize_field("output_faces", &self.output_faces)?;
        s.serialize_field("seconds", &self.seconds)?;
        s.serialize_field("filled", &self.filled())?;
        s.serialize_field("left_open", &self.left_open())?;
        s.serialize_field("excluded", &self.excluded())?;
        s.serialize_field("holes", &self.holes)?;
        s.serialize_field("clean", &self.clean)?;
        s.end()
    }
}

/// A [`HoleStatus`] as two fields: `status` (`"filled"`, `"left_open"`, `"excluded"`)
/// and `reason` (`null` for a filled hole).
fn status_and_reason<S: Serializer>(status: &HoleStatus, serializer: S) -> Result<S::Ok, S::Error> {
    let (name, reason) = match status {
        HoleStatus::Filled => ("filled", None),
        HoleStatus::LeftOpen { reason } => ("left_open", Some(reason)),
        HoleStatus::Excluded { reason } => ("excluded", Some(reason)),
    };
    let mut s = serializer.serialize_struct("HoleStatus", 2)?;
    s.serialize_field("status", name)?;
    s.serialize_field("reason", &reason)?;
    s.end()
}

/// [`MethodAttempt::inflated`] as [`MethodAttempt::kind`].
fn attempt_kind<S: Serializer>(inflated: &bool, serializer: S) -> Result<S::Ok, S::Error> {
    serializer.serialize_str(if *inflated { "inflated" } else { "plain" })
}
