//! Advancing front (AFM) and corner enhancement (EAFM): rules, planar fronts, surface fills.
//! One module per concern: the AFM rules and the EAFM corner rule one step at a time on
//! small planar fronts, whole planar fills (corners kept, AFM against EAFM, bad input),
//! fills of crafted surfaces, and fills of the shared models; the helpers they share are here.

#[path = "../common/mod.rs"]
mod common;

mod models;
mod planar;
mod rules;
mod surface;

use holefill::{HalfEdgeMesh, Mesh, NonManifoldPolicy, Patch};

fn planar_area(points: &[[f64; 2]], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| points[i as usize]);
            0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        })
        .sum()
}

fn polygon_area(p: &[[f64; 2]]) -> f64 {
    (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            0.5 * (a[0] * b[1] - a[1] * b[0])
        })
        .sum()
}

/// What every planar fill must be: a disc bounded by the boundary, in its order, covering
/// exactly the polygon (no fold, no gap, no overlap).
fn assert_planar_fill(boundary: &[[f64; 2]], points: &[[f64; 2]], triangles: &[[u32; 3]]) {
    assert_eq!(&points[..boundary.len()], boundary);
    let mesh = Mesh::new(
        points.iter().map(|q| [q[0], q[1], 0.0]).collect(),
        triangles.to_vec(),
    )
    .unwrap();
    let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Reject).expect("manifold and oriented");
    he.check_invariants().unwrap();
    let loops = he.boundary_loops();
    assert_eq!(loops.len(), 1, "one boundary loop");
    assert_eq!(loops[0].len(), boundary.len(), "the boundary is the loop");
    let n = boundary.len() as u32;
    for &h in &loops[0] {
        // boundary half-edges run against the patch: from i + 1 to i
        let (a, b) = (he.origin(h), he.dest(h));
        assert!(
            a < n && b < n && (b + 1) % n == a,
            "boundary edge {a} -> {b} follows the loop"
        );
    }
    let total = planar_area(points, triangles);
    let expected = polygon_area(boundary);
    assert!(
        (total - expected).abs() <= 1e-9 * expected.abs(),
        "area {total} vs polygon {expected}"
    );
    let signs = triangles
        .iter()
        .all(|t| planar_area(points, &[*t]) * expected > 0.0);
    assert!(signs, "every triangle is oriented like the boundary");
}

/// Appends the patch to the mesh: boundary indices map to the hole's vertices, new ones
/// to appended positions.
fn stitch(mesh: &Mesh, patch: &Patch) -> Mesh {
    let mut positions = mesh.positions.clone();
    let base = positions.len() as u32;
    positions.extend_from_slice(&patch.interior);
    let n = patch.boundary.len() as u32;
    let mut triangles = mesh.triangles.clone();
    for t in &patch.triangles {
        triangles.push(t.map(|i| {
            if i < n {
                patch.boundary[i as usize]
            } else {
                base + i - n
            }
        }));
    }
    Mesh::new(positions, triangles).expect("stitched mesh is valid")
}
