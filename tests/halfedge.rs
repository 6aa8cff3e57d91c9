//! Half-edge builder and hole detection: invariants on crafted cases, property tests on
//! random triangle soups, and the boundary loops of the shared real models.

mod common;

use holefill::{detect_holes, Error, HalfEdgeMesh, Mesh, NonManifoldPolicy};
use proptest::prelude::*;

fn mesh(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Mesh {
    Mesh::new(positions.to_vec(), triangles.to_vec()).unwrap()
}

fn split(m: &Mesh) -> HalfEdgeMesh {
    HalfEdgeMesh::build(m, NonManifoldPolicy::Split).unwrap()
}

fn tetrahedron() -> Mesh {
    mesh(
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    )
}

/// An `n × n` grid of unit cells in the plane z = 0, minus the cells in `removed`.
fn grid(n: u32, removed: &[(u32, u32)]) -> Mesh {
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push([i as f64, j as f64, 0.0]);
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            if !removed.contains(&(i, j)) {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
    }
    mesh(&positions, &triangles)
}

#[test]
fn closed_tetrahedron_has_no_boundary_and_degree_three() {
    let he = split(&tetrahedron());
    he.check_invariants().unwrap();
    assert!(he.report().is_manifold());
    assert_eq!(he.n_half_edges(), 12);
    assert!(he.boundary_loops().is_empty());
    for v in 0..4 {
        assert!(!he.is_boundary_vertex(v));
        let mut ring: Vec<u32> = he.one_ring(v).collect();
        ring.sort();
        let expected: Vec<u32> = (0..4).filter(|&w| w != v).collect();
        assert_eq!(ring, expected);
    }
    for h in 0..12 {
        assert_eq!(he.twin(he.twin(h)), h);
        assert_eq!(he.next(he.next(he.next(h))), h);
    }
}

#[test]
fn grid_border_is_one_loop_of_4n_edges() {
    let he = split(&grid(5, &[]));
    he.check_invariants().unwrap();
    let loops = he.boundary_loops();
    assert_eq!(loops.len(), 1);
    assert_eq!(loops[0].len(), 20);
    // the loop closes: each edge ends where the next begins
    for w in 0..loops[0].len() {
        let (a, b) = (loops[0][w], loops[0][(w + 1) % loops[0].len()]);
        assert_eq!(he.dest(a), he.origin(b));
    }
    let holes = detect_holes(&he);
    assert_eq!(holes.len(), 1);
    assert!((holes[0].perimeter - 20.0).abs() < 1e-12);
    assert!((holes[0].projected_area - 25.0).abs() < 1e-9);
    assert!(holes[0].projection_is_simple);
    assert!(holes[0].planarity < 1e-12);
    assert!(holes[0].is_outer_border);
}

#[test]
fn interior_hole_is_detected_with_its_measures() {
    let he = split(&grid(4, &[(1, 1), (2, 1)]));
    he.check_invariants().unwrap();
    let holes = detect_holes(&he);
    assert_eq!(holes.len(), 2);
    let inner = holes.iter().find(|h| !h.is_outer_border).unwrap();
    assert_eq!(inner.edge_count(), 6);
    assert!((inner.perimeter - 6.0).abs() < 1e-12);
    assert!((inner.projected_area - 2.0).abs() < 1e-9);
    assert!((inner.centroid[0] - 2.0).abs() < 1e-12 && (inner.centroid[1] - 1.5).abs() < 1e-12);
    assert!((inner.ring_mean_edge_length - (1.0 + 2f64.sqrt()) / 2.0).abs() < 0.15);
    // the hole's loop runs against the faces, so its plane normal faces like they do (+z)
    assert!(inner.normal[2] > 0.999);
}

#[test]
fn bow_tie_vertex_is_split_or_rejected() {
    let m = mesh(
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, -1.0, 0.0]],
        &[[0, 1, 2], [0, 3, 4]],
    );
    let he = split(&m);
    he.check_invariants().unwrap();
    assert_eq!(he.report().nonmanifold_vertices, 1);
    assert_eq!(he.report().added_vertices, 1);
    assert_eq!(he.n_vertices(), 6);
    assert_eq!(he.original_vertex(5), 0);
    let holes = detect_holes(&he);
    assert_eq!(holes.len(), 2);
    assert!(holes.iter().all(|h| h.vertices.contains(&0)));
    let (_, components) = he.face_components();
    assert_eq!(components, 2);
    assert!(matches!(
        HalfEdgeMesh::build(&m, NonManifoldPolicy::Reject),
        Err(Error::NonManifold { edges: 0, vertices: 1 })
    ));
}

#[test]
fn edge_with_three_faces_is_reported_and_kept_consistent() {
    let m = mesh(
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0], [0.5, -1.0, 0.0], [0.5, 0.0, 1.0]],
        &[[0, 1, 2], [1, 0, 3], [1, 0, 4]],
    );
    let he = split(&m);
    he.check_invariants().unwrap();
    assert_eq!(he.report().nonmanifold_edges, 1);
    assert!(HalfEdgeMesh::build(&m, NonManifoldPolicy::Reject).is_err());
}

#[test]
fn inconsistently_oriented_neighbours_are_reported() {
    let m = mesh(
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
        &[[0, 1, 2], [1, 2, 3]],
    );
    let he = split(&m);
    he.check_invariants().unwrap();
    assert_eq!(he.report().inconsistent_edges, 1);
    assert!(HalfEdgeMesh::build(&m, NonManifoldPolicy::Reject).is_err());
}

#[test]
fn degenerate_faces_are_skipped() {
    let m = mesh(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2], [0, 0, 1]]);
    let he = split(&m);
    he.check_invariants().unwrap();
    assert_eq!(he.n_faces(), 1);
    assert_eq!(he.input_face(0), 0);
    assert_eq!(he.report().degenerate_faces, 1);
}

#[test]
fn holes_meeting_at_a_corner_are_two_loops() {
    // holes in cells (1,1) and (2,2) touch at grid vertex (2,2): traced along the surface
    // they form one loop through it twice, which is cut there into the two squares
    let m = grid(4, &[(1, 1), (2, 2)]);
    let pinch = 2 * 5 + 2;
    let he = split(&m);
    he.check_invariants().unwrap();
    assert_eq!(he.report().nonmanifold_vertices, 1);
    let holes = detect_holes(&he);
    let inner: Vec<_> = holes.iter().filter(|h| !h.is_outer_border).collect();
    assert_eq!(inner.len(), 2);
    for h in inner {
        assert_eq!(h.edge_count(), 4);
        assert_eq!(h.vertices.iter().filter(|&&v| v == pinch).count(), 1);
        assert_eq!(h.pinch_vertices, vec![pinch]);
        assert!(h.projection_is_simple);
        assert!((h.projected_area - 1.0).abs() < 1e-12);
    }
}

#[test]
fn loop_through_a_pinch_vertex_twice_is_cut_into_border_and_hole() {
    // removing a corner cell and the centre cell of a 3×3 grid joins the outer border and
    // the inner hole at grid vertex (1,1): the traced loop visits it twice (16 edges)
    let m = grid(3, &[(0, 0), (1, 1)]);
    let pinch = 4 + 1;
    let he = split(&m);
    he.check_invariants().unwrap();
    let traced = he.boundary_loops();
    assert_eq!(traced.len(), 1);
    assert_eq!(traced[0].len(), 16);
    let twice = traced[0].iter().filter(|&&h| he.original_vertex(he.origin(h)) == pinch).count();
    assert_eq!(twice, 2);
    let mut holes = detect_holes(&he);
    holes.sort_by_key(|h| h.edge_count());
    assert_eq!(holes.len(), 2);
    assert_eq!((holes[0].edge_count(), holes[1].edge_count()), (4, 12));
    assert!(!holes[0].is_outer_border && holes[1].is_outer_border);
    for h in &holes {
        assert_eq!(h.pinch_vertices, vec![pinch]);
        assert!(h.projection_is_simple);
        let mut distinct = h.vertices.clone();
        distinct.sort();
        distinct.dedup();
        assert_eq!(distinct.len(), h.vertices.len());
    }
    assert!((holes[0].projected_area - 1.0).abs() < 1e-12);
}

#[test]
fn hole_order_is_deterministic() {
    let m = grid(6, &[(1, 1), (4, 4), (1, 4), (4, 1)]);
    let a = detect_holes(&split(&m));
    let b = detect_holes(&split(&m));
    assert_eq!(a, b);
    assert_eq!(a.len(), 5);
}

#[test]
fn invalid_meshes_are_refused() {
    assert!(matches!(Mesh::new(vec![[0.0; 3]; 3], vec![]), Err(Error::NoFaces { vertices: 3 })));
    assert!(matches!(
        Mesh::new(vec![[0.0; 3], [f64::NAN, 0.0, 0.0], [1.0; 3]], vec![[0, 1, 2]]),
        Err(Error::NonFiniteVertex { vertex: 1, .. })
    ));
    assert!(matches!(
        Mesh::new(vec![[0.0; 3]; 3], vec![[0, 1, 3]]),
        Err(Error::IndexOutOfRange { face: 0, index: 3, vertices: 3 })
    ));
    assert!(matches!(
        Mesh::from_indices(vec![[0.0; 3]; 3], &[[0, -1, 2]]),
        Err(Error::IndexOutOfRange { .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// On any triangle soup the builder never panics, and with the Split policy its
    /// invariants hold and every input face and vertex is accounted for.
    #[test]
    fn builder_never_panics_and_keeps_invariants(
        n in 3usize..24,
        raw in proptest::collection::vec((0u32..24, 0u32..24, 0u32..24), 1..60),
    ) {
        let positions: Vec<[f64; 3]> =
            (0..n).map(|i| [(i % 5) as f64, (i / 5) as f64, ((i * 7) % 3) as f64]).collect();
        let triangles: Vec<[u32; 3]> =
            raw.iter().map(|&(a, b, c)| [a % n as u32, b % n as u32, c % n as u32]).collect();
        let m = Mesh::new(positions, triangles.clone()).unwrap();
        let he = HalfEdgeMesh::build(&m, NonManifoldPolicy::Split).unwrap();
        prop_assert_eq!(he.check_invariants(), Ok(()));
        let degenerate = triangles.iter().filter(|t| t[0] == t[1] || t[1] == t[2] || t[0] == t[2]).count();
        prop_assert_eq!(he.n_faces() + degenerate, triangles.len());
        for f in 0..he.n_faces() as u32 {
            let input = triangles[he.input_face(f) as usize];
            let got = he.face_vertices(f).map(|v| he.original_vertex(v));
            prop_assert_eq!(got, input);
        }
        for lp in he.boundary_loops() {
            prop_assert!(lp.iter().all(|&h| he.is_boundary(h)));
        }
        let rejected = HalfEdgeMesh::build(&m, NonManifoldPolicy::Reject);
        prop_assert_eq!(rejected.is_ok(), he.report().is_manifold());
    }
}

fn shared_hole_count(name: &str) -> Option<usize> {
    let m = common::shared_model(name)?;
    Some(detect_holes(&split(&m)).len())
}

#[test]
fn shared_models_have_their_known_holes() {
    for (name, holes) in [("stanford-bunny.obj", 5), ("teapot.obj", 6), ("suzanne.obj", 4), ("woody.obj", 1)] {
        let Some(found) = shared_hole_count(name) else { return };
        assert_eq!(found, holes, "{name}");
    }
    for name in ["spot.obj", "cow.obj", "homer.obj", "fandisk.obj", "rocker-arm.obj"] {
        let Some(found) = shared_hole_count(name) else { return };
        assert_eq!(found, 0, "{name} is closed");
    }
}

#[test]
fn face_components_are_numbered_by_their_smallest_face() {
    // faces 0 and 3 form a quad, face 1 stands alone, faces 2 and 4 form another quad
    let q = |x: f64| [[x, 0.0, 0.0], [x + 1.0, 0.0, 0.0], [x + 1.0, 1.0, 0.0], [x, 1.0, 0.0]];
    let positions: Vec<[f64; 3]> = q(0.0).into_iter().chain(q(3.0)).chain(q(6.0)).collect();
    let m = mesh(&positions, &[[0, 1, 2], [4, 5, 6], [8, 9, 10], [0, 2, 3], [8, 10, 11]]);
    let he = split(&m);
    let (component, count) = he.face_components();
    assert_eq!(count, 3);
    assert_eq!(component, &[0, 1, 2, 0, 2]);
}
