//! The options of [`clean`](super::clean) and its report.

use crate::error::{Error, Result};

/// Which cleaning steps run. [`CleanOptions::default`] runs every step except the removal
/// of small components; [`CleanOptions::non_destructive`] runs only steps that lose no data.
///
/// ```
/// use holefill::CleanOptions;
/// let options = CleanOptions { min_component_area_ratio: Some(0.01), ..CleanOptions::default() };
/// assert!(options.validate().is_ok());
/// assert!(CleanOptions { weld_tolerance: Some(-1.0), ..options }.validate().is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CleanOptions {
    /// Weld vertices closer than this distance (`Some(0.0)`: identical positions only;
    /// `None`: no welding). Must be finite and not negative.
    pub weld_tolerance: Option<f64>,
    /// Weld only the vertices at the ends of edges that welding makes one edge (the seams
    /// of a file), so that welding never joins surfaces at a single point (a pinch vertex,
    /// such as those [`CleanOptions::split_nonmanifold_vertices`] makes).
    pub weld_only_joining_edges: bool,
    /// Remove faces that repeat a vertex (after welding).
    pub remove_degenerate_faces: bool,
    /// Remove faces with the same three vertices as an earlier face.
    pub remove_duplicate_faces: bool,
    /// Resolve edges with more than two faces by removing the fewest faces.
    pub resolve_illegal_edges: bool,
    /// Flip triangles whose orientation disagrees with their component.
    pub fix_orientation: bool,
    /// Remove faces that keep a component from being orientable (a Möbius band).
    pub remove_non_orientable: bool,
    /// Remove components whose area is below this fraction of the largest component's.
    /// Must lie in `[0, 1]`.
    pub min_component_area_ratio: Option<f64>,
    /// Duplicate vertices whose faces form several fans (pinch vertices), once per fan.
    pub split_nonmanifold_vertices: bool,
    /// Drop vertices that no face uses.
    pub remove_unreferenced_vertices: bool,
}

impl Default for CleanOptions {
    /// Every step, with welding of identical positions, except the removal of small
    /// components.
    fn default() -> Self {
        CleanOptions {
            weld_tolerance: Some(0.0),
            weld_only_joining_edges: false,
            remove_degenerate_faces: true,
            remove_duplicate_faces: true,
            resolve_illegal_edges: true,
            fix_orientation: true,
            remove_non_orientable: true,
            min_component_area_ratio: None,
            split_nonmanifold_vertices: true,
            remove_unreferenced_vertices: true,
        }
    }
}

impl CleanOptions {
    /// Only the steps that lose no data: welding of identical positions where that joins
    /// edges, removal of degenerate and duplicate faces, and orientation fixing. No face is
    /// removed for illegal edges, non-orientability or size, no vertex is dropped or split,
    /// and no two surfaces are joined at a point.
    ///
    /// ```
    /// use holefill::{clean, CleanOptions, Mesh};
    /// // three triangles on the edge 0-1: the default resolves it, this keeps all three
    /// let mesh = Mesh::new(
    ///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]],
    ///     vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    /// ).unwrap();
    /// let (out, report) = clean(&mesh, &CleanOptions::non_destructive()).unwrap();
    /// assert_eq!((out.triangles.len(), report.illegal_edges), (3, 1));
    /// assert_eq!(clean(&mesh, &CleanOptions::default()).unwrap().0.triangles.len(), 2);
    /// ```
    pub fn non_destructive() -> Self {
        CleanOptions {
            weld_tolerance: Some(0.0),
            weld_only_joining_edges: true,
            remove_degenerate_faces: true,
            remove_duplicate_faces: true,
            resolve_illegal_edges: false,
            fix_orientation: true,
            remove_non_orientable: false,
            min_component_area_ratio: None,
            split_nonmanifold_vertices: false,
            remove_unreferenced_vertices: false,
        }
    }

    /// Checks the ranges: a finite, non-negative weld tolerance and an area ratio in
    /// `[0, 1]`; anything else is [`Error::InvalidOption`].
    pub fn validate(&self) -> Result<()> {
        if let Some(t) = self.weld_tolerance {
            if !(t.is_finite() && t >= 0.0) {
                return Err(Error::InvalidOption {
                    name: "weld_tolerance",
                    reason: format!("{t} is not a finite distance >= 0"),
                });
            }
        }
        if let Some(r) = self.min_component_area_ratio {
            if !(0.0..=1.0).contains(&r) {
                return Err(Error::InvalidOption {
                    name: "min_component_area_ratio",
                    reason: format!("{r} is not in [0, 1]"),
                });
            }
        }
        Ok(())
    }
}

/// What [`clean`](super::clean) did; every count is of elements changed, removed or
/// added, except `illegal_edges`, `non_orientable_edges`, `components` and
/// `manifold_components`, which count what was found.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct CleanReport {
    /// Vertices of the input.
    pub input_vertices: usize,
    /// Faces of the input.
    pub input_faces: usize,
    /// Vertices of the result.
    pub output_vertices: usize,
    /// Faces of the result.
    pub output_faces: usize,
    /// Vertices welded onto another vertex (step 1).
    pub vertices_welded: usize,
    /// Faces removed because they repeat a vertex (step 2).
    pub degenerate_faces_removed: usize,
    /// Faces removed because an earlier face has the same vertices (step 2).
    pub duplicate_faces_removed: usize,
    /// Edges with more than two faces, found after step 2 (counted even when they are not
    /// resolved).
    pub illegal_edges: usize,
    /// Faces removed to resolve them (step 4).
    pub faces_removed_for_illegal_edges: usize,
    /// Faces whose orientation was reversed (step 5).
    pub faces_flipped: usize,
    /// Edges where the orientation search met itself with the wrong direction: one per
    /// cut that a non-orientable component needs (step 5; counted before any removal, and
    /// only when orientation fixing or non-orientable removal runs).
    pub non_orientable_edges: usize,
    /// Faces removed to make the components orientable (step 5).
    pub faces_removed_non_orientable: usize,
    /// Connected components after step 2, faces joined across every shared edge.
    pub components: usize,
    /// Connected components after step 2 with faces joined only across edges that have
    /// exactly two faces (so pieces glued on by an illegal edge count on their own; this
    /// is how trimesh counts components).
    pub manifold_components: usize,
    /// Components removed for their small area (step 6).
    pub components_removed: usize,
    /// Faces of those components.
    pub faces_removed_small_components: usize,
    /// Vertices whose faces formed several fans, split in step 7.
    pub nonmanifold_vertices_split: usize,
    /// Vertices added by that split.
    pub vertices_added_by_split: usize,
    /// Vertices dropped because no face used them (step 8).
    pub unreferenced_vertices_removed: usize,
}
