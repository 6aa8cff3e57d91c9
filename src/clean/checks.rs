//! Whether cleaning would change a mesh, told without cleaning it.

use std::hash::{BuildHasher, BuildHasherDefault};

use glam::DVec3;

use super::report::CleanReport;
use crate::mesh::topology::WordHasher;
use crate::mesh::Mesh;

/// Whether two vertices of `positions` have the same position (what welding with
/// tolerance 0 merges). The vertices are sorted by a hash of their position and only
/// those of equal hash compared: a sort of small pairs, several times quicker on millions
/// of vertices than the hash map of [`weld_identical`](super::weld::weld_identical),
/// which also finds the first vertex of each position.
pub(crate) fn shares_positions(positions: &[[f64; 3]]) -> bool {
    // adding 0.0 turns -0.0 into 0.0, as welding does
    let key = |v: u32| positions[v as usize].map(|c| (c + 0.0).to_bits());
    let hasher = BuildHasherDefault::<WordHasher>::default();
    let mut hashed: Vec<(u64, u32)> =
        (0..positions.len() as u32).map(|v| (hasher.hash_one(key(v)), v)).collect();
    hashed.sort_unstable();
    hashed.chunk_by(|a, b| a.0 == b.0).any(|run| {
        run.iter()
            .enumerate()
            .any(|(i, a)| run[i + 1..].iter().any(|b| key(a.1) == key(b.1)))
    })
}

/// The report of `clean(mesh, &CleanOptions::non_destructive())` when that cleaning
/// would give `mesh` back unchanged, told from its half-edge view `he` (built with any
/// policy) and [`shares_positions`] of its positions (`shared`); `None` when it would
/// change something.
///
/// The cleaning changes nothing exactly when no two vertices share a position, no face
/// repeats a vertex or the vertices of another face, and no closed component faces
/// inward. Without degenerate faces, edges of more than two faces and edge pairs run the
/// same way (which the view counts), the faces are consistently oriented, the two-face
/// edges are the view's twins, and a face with the vertices of another one is paired with
/// it on all three edges: a component of two faces. The volume of a closed component is
/// summed as the cleaning sums it, so the sign test is the same.
pub(crate) fn unchanged_by_non_destructive(
    mesh: &Mesh,
    he: &crate::mesh::HalfEdgeMesh,
    shared: bool,
) -> Option<CleanReport> {
    let (face_component, n_components) = he.face_components();
    let found = he.report();
    if shared || found.degenerate_faces > 0 || found.nonmanifold_edges > 0 || found.inconsistent_edges > 0 {
        return None;
    }
    let tris = &mesh.triangles;
    let mut faces = vec![0u32; n_components];
    let mut seed = vec![u32::MAX; n_components];
    for (f, &c) in face_component.iter().enumerate() {
        faces[c as usize] += 1;
        seed[c as usize] = seed[c as usize].min(f as u32);
    }
    let same_vertices = |f: u32, g: u32| {
        let (mut a, mut b) = (tris[f as usize], tris[g as usize]);
        a.sort_unstable();
        b.sort_unstable();
        a == b
    };
    if (0..n_components).any(|c| faces[c] == 2 && {
        let f = seed[c];
        he.face(he.twin(3 * f)).is_some_and(|g| same_vertices(f, g))
    }) {
        return None;
    }
    let mut closed = vec![true; n_components];
    for h in 3 * he.n_faces() as u32..he.n_half_edges() as u32 {
        if let Some(f) = he.face(he.twin(h)) {
            closed[face_component[f as usize] as usize] = false;
        }
    }
    let origin: Vec<DVec3> = seed
        .iter()
        .map(|&s| DVec3::from_array(mesh.positions[tris[s as usize][0] as usize]))
        .collect();
    let mut volume = vec![0.0f64; n_components];
    for (t, &c) in tris.iter().zip(face_component) {
        let c = c as usize;
        if closed[c] {
            let [a, b, d] = t.map(|v| DVec3::from_array(mesh.positions[v as usize]) - origin[c]);
            volume[c] += a.dot(b.cross(d));
        }
    }
    if volume.iter().any(|&v| v < 0.0) {
        return None;
    }
    Some(CleanReport {
        input_vertices: mesh.positions.len(),
        input_faces: tris.len(),
        output_vertices: mesh.positions.len(),
        output_faces: tris.len(),
        components: n_components,
        manifold_components: n_components,
        ..CleanReport::default()
    })
}

#[cfg(test)]
mod tests {
    use super::super::weld::weld_identical;
    use super::shares_positions;

    #[test]
    fn shares_positions_agrees_with_welding() {
        let grid: Vec<[f64; 3]> = (0..2000).map(|i| [(i % 37) as f64 * 0.1, (i / 37) as f64 * 0.3, 1.0]).collect();
        assert!(!shares_positions(&grid));
        let mut repeated = grid.clone();
        repeated.push(grid[1234]);
        assert!(shares_positions(&repeated));
        // -0.0 and 0.0 are one position to welding, and to the check
        let signed = vec![[0.0, 1.0, 2.0], [-0.0, 1.0, 2.0], [3.0, 4.0, 5.0]];
        assert!(shares_positions(&signed));
        for points in [&grid, &repeated, &signed] {
            let welded = weld_identical(points).iter().enumerate().any(|(v, &r)| r as usize != v);
            assert_eq!(shares_positions(points), welded);
        }
    }
}
