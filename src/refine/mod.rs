//! Refinement of a patch to the density of the mesh around its hole.
//!
//! The subdivision step of the water-tight paper (Liu, Burschka & Hirzinger, after
//! P. Liepa, *Filling holes in meshes*, SGP 2003): the patch is subdivided until its edges
//! match the mean edge length of the ring of faces around the hole, times a density
//! factor, with Delaunay edge flips and tangential relaxation inside the patch. It is done
//! here as an isotropic remeshing restricted to the patch (M. Botsch, L. Kobbelt, *A
//! remeshing approach to multiresolution modeling*, SGP 2004): edges longer than 4/3 of
//! the target are split at their midpoints, edges shorter than 4/5 of it are collapsed
//! (only where the link condition holds, nothing folds and no edge becomes too long),
//! edges whose opposite angles sum to more than 180° are flipped, and the new vertices are
//! moved to the area-weighted centroid of their faces within their tangent plane. The
//! loop's edges and vertices are never split, flipped, collapsed or moved, and no new
//! edge joins two loop vertices.

mod collapse;
mod flip;
mod relax;
mod split;
mod work;

use glam::DVec3;

use crate::holes::Hole;
use crate::mesh::topology::{WordMap, WordSet};
use crate::mesh::HalfEdgeMesh;
use crate::patch::{Declined, Patch};
use split::SPLIT_ABOVE;
use work::{tri_normal, Work};

/// How much work a refinement does: split / collapse / flip / relax rounds, then
/// relaxation sweeps.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Passes {
    rounds: usize,
    final_relaxations: usize,
    /// Decline when splitting would take the patch beyond this many times its triangles.
    max_growth: Option<usize>,
}

impl Passes {
    /// What [`refine_patch`] does. Five rounds and three final sweeps measured as good as
    /// eight and four (median Chamfer of the benchmark's cut holes within 1 %, p5 minimum
    /// angle within 1° on spot, cow, homer and fandisk) for 40 % less work; four and two
    /// lost 6° of p5 angle on the smallest holes.
    pub(crate) const FULL: Passes = Passes {
        rounds: 5,
        final_relaxations: 3,
        max_growth: None,
    };
    /// Enough before fairing, which moves every new vertex, when a full refinement follows
    /// it: three rounds and one sweep gave the same cut-hole Chamfer medians (within 1 %)
    /// and p5 angles (within 1°) as a full one there, for 4 % less time of the whole fill
    /// of the bunny.
    pub(crate) const BEFORE_FAIRING: Passes = Passes {
        rounds: 3,
        final_relaxations: 1,
        max_growth: None,
    };
    /// The full refinement of a faired patch, which was refined before fairing: one that
    /// would need more than six times its triangles at once has been stretched far beyond
    /// the refined surface (a fairing that overshoots, as the triharmonic one can on a
    /// coarse mesh) and is declined instead of refined. Measured: beetle's 84-edge hole,
    /// whose triharmonic patch of 892 triangles swelled to 14,248 during refinement (29 ms)
    /// and then folded; on the benchmark's cut holes the most was 3.2 times, on the way to
    /// 1.9 times at the end.
    pub(crate) const AFTER_FAIRING: Passes = Passes {
        max_growth: Some(6),
        ..Passes::FULL
    };
}

/// Size of a loop vertex relative to its longest loop edge (at least the target): above
/// 3/4, so that the edges of the triangle on a loop edge, which cannot all be shorter than
/// half the loop edge, are never split without end.
const LOOP_SIZE_SHARE: f64 = 0.76;


/// Pairs of loop positions whose vertices the mesh joins by an edge (loop edges
/// included), through the fan of each loop vertex beside the hole.
fn mesh_chords(mesh: &HalfEdgeMesh, hole: &Hole) -> WordSet<(u32, u32)> {
    let index: WordMap<u32, u32> = hole
        .vertices
        .iter()
        .enumerate()
        .map(|(i, &v)| (v, i as u32))
        .collect();
    let nh = mesh.n_half_edges() as u32;
    let mut out = WordSet::default();
    for (i, &h) in hole.half_edges.iter().enumerate() {
        if h >= nh {
            continue;
        }
        for e in mesh.outgoing_half_edges(mesh.origin(h)) {
            if let Some(&j) = index.get(&mesh.original_vertex(mesh.dest(e))) {
                let i = i as u32;
                out.insert((i.min(j), i.max(j)));
            }
        }
    }
    out
}

/// Refines `patch` (a patch of `hole` in `mesh`) until its edges are about the mean edge
/// length of the ring of faces around the hole ([`Hole::ring_mean_edge_length`]) times
/// `density` (1: the same density; 2: edges twice as long).
///
/// Isotropic remeshing restricted to the patch, in rounds of splits of long edges,
/// collapses of short ones, Delaunay flips and tangential relaxation (see the
/// [module](self) for the papers and the rules). The loop's vertices and edges, the mesh
/// and the patch's orientation stay as they are; no edge between two loop vertices is
/// added. The result depends only on its input. A patch that does not belong to the
/// hole, or a `density` that is not a positive finite number, is [`Declined`].
///
/// ```
/// use holefill::{detect_holes, refine::refine_patch, HalfEdgeMesh, Mesh, NonManifoldPolicy, Patch};
/// // a flat 8 × 8 ring of unit squares around a 4 × 4 hole, closed by two triangles
/// let n = 8;
/// let mut positions = Vec::new();
/// for j in 0..=n { for i in 0..=n { positions.push([i as f64, j as f64, 0.0]); } }
/// let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
/// let mut triangles = Vec::new();
/// for j in 0..n { for i in 0..n {
///     if (2..6).contains(&i) && (2..6).contains(&j) { continue; }
///     triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
///     triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
/// } }
/// let mesh = Mesh::new(positions, triangles).unwrap();
/// let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap();
/// let hole = detect_holes(&he).into_iter().find(|h| !h.is_outer_border).unwrap();
/// let fan: Vec<[u32; 3]> = (1..15).map(|k| [0, k, k + 1]).collect();
/// let coarse = Patch { boundary: hole.vertices.clone(), interior: vec![], triangles: fan };
/// let fine = refine_patch(&he, &hole, &coarse, 1.0).unwrap();
/// assert!(fine.interior.len() >= 5);
/// assert!(fine.triangles.len() > coarse.triangles.len());
/// ```
pub fn refine_patch(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    patch: &Patch,
    density: f64,
) -> Result<Patch, Declined> {
    refine_patch_with(mesh, hole, patch, density, Passes::FULL)
}

/// [`refine_patch`] with the amount of work given.
pub(crate) fn refine_patch_with(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    patch: &Patch,
    density: f64,
    passes: Passes,
) -> Result<Patch, Declined> {
    if !(density > 0.0 && density.is_finite()) {
        return Err(Declined::new(format!(
            "refinement: density {density} is not a positive number"
        )));
    }
    patch.check_belongs_to(mesh, hole, "refinement")?;
    let nb = patch.boundary.len();
    if nb < 3 {
        return Err(Declined::new(
            "refinement: the patch does not belong to this hole",
        ));
    }
    let mut points: Vec<DVec3> = patch.boundary.iter().map(|&v| mesh.position(v)).collect();
    let loop_mean = (0..nb)
        .map(|i| (points[(i + 1) % nb] - points[i]).length())
        .sum::<f64>()
        / nb as f64;
    let ring = if hole.ring_mean_edge_length > 0.0 && hole.ring_mean_edge_length.is_finite() {
        hole.ring_mean_edge_length
    } else {
        loop_mean
    };
    let target = ring * density;
    if !(target > 0.0 && target.is_finite()) {
        return Err(Declined::new("refinement: the loop has no length"));
    }
    // a loop edge cannot be split, so the triangle on it keeps an edge of at least half
    // its length: loop vertices with long loop edges get a larger size
    let mut size: Vec<f64> = (0..nb)
        .map(|i| {
            let longest = (points[(i + 1) % nb] - points[i])
                .length()
                .max((points[i] - points[(i + nb - 1) % nb]).length());
            target.max(LOOP_SIZE_SHARE * longest)
        })
        .collect();
    size.resize(nb + patch.interior.len(), target);
    points.extend(patch.interior.iter().map(|p| DVec3::from_array(*p)));
    let largest = size.iter().copied().fold(target, f64::max);
    let mut work = Work::new(points, size, nb, &patch.triangles)?;
    work.mesh_chords = mesh_chords(mesh, hole);
    if let Some(growth) = passes.max_growth {
        work.max_live_faces = growth * patch.triangles.len();
        // splitting keeps the area and ends with no edge longer than SPLIT_ABOVE times the
        // largest size, so with at least the area over that equilateral triangle's: a patch
        // that must grow beyond the limit is declined before any split
        let area: f64 = work.tris.iter().map(|&t| 0.5 * tri_normal(work.points(t)).length()).sum();
        let widest = 3f64.sqrt() / 4.0 * (SPLIT_ABOVE * largest).powi(2);
        if area / widest > work.max_live_faces as f64 {
            return Err(work.growth_refusal());
        }
    }
    for _ in 0..passes.rounds {
        work.split_long()?;
        work.collapse_short();
        work.flip_all();
        work.relax();
    }
    for _ in 0..passes.final_relaxations {
        work.flip_all();
        work.relax();
    }
    work.flip_all();
    Ok(work.into_patch(patch.boundary.clone()))
}
