//! The fill engine: disc-shaped holes cut from the closed shared models, the real open
//! models, and rule tests of each method on crafted loops. One module per concern: the
//! engine (methods, fallbacks, threads, exclusion, validation), each method's rules on
//! crafted loops, the shape of a patch (inflation, pillows), loops that pass through the
//! mesh, and cleaning before the fill; the helpers they share are here.

#[path = "../common/mod.rs"]
mod common;

mod cleaning;
mod engine;
mod methods;
mod pierced;
mod shaping;

use common::euler_characteristic;
use holefill::{self_intersections, HalfEdgeMesh, Mesh, NonManifoldPolicy};

fn mesh(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Mesh {
    Mesh::new(positions, triangles).unwrap()
}

/// Closed, manifold, consistently oriented (the builder refuses inconsistent edges),
/// structurally sound, without self-intersections, with the given Euler characteristic,
/// and starting with the input's triangles.
fn assert_closed_clean(input: &Mesh, output: &Mesh, euler: i64, what: &str) {
    let he = HalfEdgeMesh::build(output, NonManifoldPolicy::Reject)
        .unwrap_or_else(|e| panic!("{what}: output not manifold/oriented: {e}"));
    he.check_invariants()
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        he.boundary_loops().is_empty(),
        "{what}: output has {} boundary loops",
        he.boundary_loops().len()
    );
    assert_eq!(
        euler_characteristic(output),
        euler,
        "{what}: Euler characteristic not restored"
    );
    assert_eq!(
        &output.triangles[..input.triangles.len()],
        &input.triangles[..],
        "{what}: original triangles changed"
    );
    assert_eq!(
        &output.positions[..input.positions.len()],
        &input.positions[..],
        "{what}: original vertices changed"
    );
    // pairs among the input's own faces are the input's business (cow.obj has some)
    let new_faces = input.triangles.len() as u32;
    let si: Vec<(u32, u32)> = self_intersections(output)
        .into_iter()
        .filter(|&(_, g)| g >= new_faces)
        .collect();
    assert!(
        si.is_empty(),
        "{what}: {} new self-intersecting face pairs, e.g. {:?}",
        si.len(),
        &si[..si.len().min(3)]
    );
}

/// A planar grid of `n × n` unit squares (z = 0) without the cells for which `hole` is
/// true; triangles face +z.
fn grid_with_hole(n: usize, hole: impl Fn(usize, usize) -> bool) -> Mesh {
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let positions = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| [i as f64, j as f64, 0.0]))
        .collect();
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            if !hole(i, j) {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
    }
    mesh(positions, triangles)
}
