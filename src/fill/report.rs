//! What [`fill_holes`](super::fill_holes) is asked and what it answers: the methods
//! ([`FillMethod`]), the options ([`FillOptions`]) and the report of every hole
//! ([`FillReport`], [`HoleReport`]).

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


/// What [`fill_holes`] fills and how.
#[derive(Debug, Clone, PartialEq)]
pub struct FillOptions {
    /// The method for every hole; `Auto` chooses per hole and falls back to the others.
    pub method: FillMethod,
    /// Leave holes with more boundary edges than this open.
    pub max_hole_edges: Option<usize>,
    /// Leave holes whose diameter (largest distance between two loop vertices) exceeds
    /// this open.
    pub max_hole_diameter: Option<f64>,
    /// Leave the outer border of each component open ([`Hole::is_outer_border`]).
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
    /// Clean the mesh first with [`CleanOptions::non_destructive`] (weld identical
    /// positions along seams, drop degenerate and duplicate faces, orient), so that the
    /// seams of a file are not taken for holes; the result then starts with the cleaned
    /// mesh. The Python
    /// and command-line interfaces do this by default.
    pub clean_first: bool,
    /// Fill the holes whose own loop passes through the mesh ([`LOOP_PASSES_THROUGH_MESH`])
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
    /// No method filled it cleanly; the reason of the last try.
    LeftOpen { reason: String },
    /// The options excluded it.
    Excluded { reason: String },
}

/// One method tried on a hole, and why it was not used (`None`: it was).
#[derive(Debug, Clone, PartialEq)]
pub struct MethodAttempt {
    pub method: FillMethod,
    /// Whether this was the inflated retry of the method ([`crate::fair::inflate_patch`])
    /// rather than its plain patch.
    pub inflated: bool,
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
#[derive(Debug, Clone, PartialEq)]
pub struct HoleReport {
    /// Index of the hole in [`detect_holes`](crate::detect_holes) order.
    pub index: usize,
    /// Number of edges of the loop.
    pub boundary_edges: usize,
    pub perimeter: f64,
    /// The method whose patch was stitched.
    pub method: Option<FillMethod>,
    /// Every method tried, in order.
    pub tried: Vec<MethodAttempt>,
    pub new_vertices: usize,
    pub new_faces: usize,
    /// Wall time spent on this hole (methods and validation).
    pub seconds: f64,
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

/// What [`fill_holes`] did, hole by hole.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FillReport {
    pub holes: Vec<HoleReport>,
    pub input_vertices: usize,
    pub input_faces: usize,
    pub output_vertices: usize,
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

    /// The report as a JSON object (`holes` is a list with one object per hole).
    pub fn to_json(&self) -> String {
        let mut s = String::new();
        s.push_str(&format!(
            "{{\"input_vertices\":{},\"input_faces\":{},\"output_vertices\":{},\"output_faces\":{},\"seconds\":{},\"filled\":{},\"left_open\":{},\"excluded\":{},\"holes\":[",
            self.input_vertices,
            self.input_faces,
            self.output_vertices,
            self.output_faces,
            json_number(self.seconds),
            self.filled(),
            self.left_open(),
            self.excluded()
        ));
        for (k, h) in self.holes.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            let (status, reason) = match &h.status {
                HoleStatus::Filled => ("filled", None),
                HoleStatus::LeftOpen { reason } => ("left_open", Some(reason)),
                HoleStatus::Excluded { reason } => ("excluded", Some(reason)),
            };
            let tried: Vec<String> = h
                .tried
                .iter()
                .map(|t| {
                    format!(
                        "{{\"method\":\"{}\",\"attempt\":\"{}\",\"declined\":{}}}",
                        t.method.name(),
                        t.kind(),
                        t.declined.as_deref().map_or("null".to_string(), json_string)
                    )
                })
                .collect();
            s.push_str(&format!(
                "{{\"index\":{},\"boundary_edges\":{},\"perimeter\":{},\"method\":{},\"tried\":[{}],\"new_vertices\":{},\"new_faces\":{},\"seconds\":{},\"status\":\"{}\",\"reason\":{},\"refined\":{},\"fairing\":\"{}\",\"shape_note\":{},\"crossing\":{}}}",
                h.index,
                h.boundary_edges,
                json_number(h.perimeter),
                h.method.map_or("null".to_string(), |m| format!("\"{}\"", m.name())),
                tried.join(","),
                h.new_vertices,
                h.new_faces,
                json_number(h.seconds),
                status,
                reason.map_or("null".to_string(), |r| json_string(r)),
                h.refined,
                h.fairing.name(),
                h.shape_note.as_deref().map_or("null".to_string(), json_string),
                h.crossing.as_deref().map_or("null".to_string(), json_string),
            ));
        }
        s.push_str("],\"clean\":");
        match &self.clean {
            Some(c) => {
                let fields: Vec<String> = c.counts().iter().map(|(k, v)| format!("\"{k}\":{v}")).collect();
                s.push_str(&format!("{{{}}}", fields.join(",")));
            }
            None => s.push_str("null"),
        }
        s.push('}');
        s
    }
}

fn json_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".to_string()
    }
}

pub(crate) fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
