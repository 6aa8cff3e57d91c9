//! Welding: identical positions, seams in the non-destructive cleaning (never surfaces
//! touching at a point), positions within the tolerance, everything welded away.

use crate::{assert_manifold, mesh, run, SQUARE};
use holefill::{clean, CleanOptions, Error, HalfEdgeMesh, NonManifoldPolicy};

#[test]
fn identical_positions_are_welded() {
    // the second triangle has its own copies of the shared corners; one copy is -0.0
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0, -0.0, 0.0],
        [-0.0, 1.0, -0.0],
    ];
    let m = mesh(&p, &[[0, 1, 2], [5, 4, 3]]);
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.vertices_welded, 2);
    assert_eq!(report.unreferenced_vertices_removed, 2);
    assert_eq!(out.positions, SQUARE.to_vec());
    assert_eq!(out.triangles, vec![[0, 1, 2], [2, 1, 3]]);
    let he = assert_manifold(&out);
    assert_eq!(he.boundary_loops().len(), 1);

    // without welding the two triangles stay apart
    let (out, report) = run(
        &m,
        &CleanOptions {
            weld_tolerance: None,
            ..CleanOptions::default()
        },
    );
    assert_eq!((report.vertices_welded, report.components), (0, 2));
    assert_eq!(out.positions.len(), 6);
}

#[test]
fn non_destructive_welds_seams_but_never_joins_surfaces_at_a_point() {
    // triangles 0 and 1 share an edge through copies of two corners (a seam); triangle 2
    // touches triangle 0 only at a copy of corner 0 (a pinch, as splitting one leaves it)
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
    ];
    let m = mesh(&p, &[[0, 1, 2], [5, 4, 3], [6, 7, 8]]);
    let (out, report) = run(&m, &CleanOptions::non_destructive());
    assert_eq!(report.vertices_welded, 2, "the seam's two copies weld, the pinch's does not");
    assert_eq!(out.triangles, vec![[0, 1, 2], [2, 1, 3], [6, 7, 8]]);
    let he = HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject);
    assert!(he.is_ok(), "no pinch vertex made: {:?}", he.err());
    // welding by position alone joins the pinch too
    let by_position = CleanOptions {
        weld_only_joining_edges: false,
        ..CleanOptions::non_destructive()
    };
    let (out, report) = run(&m, &by_position);
    assert_eq!(report.vertices_welded, 3);
    assert_eq!(out.triangles[2], [0, 7, 8]);
}

#[test]
fn near_positions_weld_within_the_tolerance() {
    let e = 1e-7;
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0 + e, -e, 0.0],
        [0.0, 1.0 - e, e],
    ];
    let m = mesh(&p, &[[0, 1, 2], [5, 4, 3]]);
    let exact = run(&m, &CleanOptions::default()).1;
    assert_eq!((exact.vertices_welded, exact.components), (0, 2));
    let (out, report) = run(
        &m,
        &CleanOptions {
            weld_tolerance: Some(1e-6),
            ..CleanOptions::default()
        },
    );
    assert_eq!((report.vertices_welded, report.components), (2, 1));
    assert_eq!(
        out.positions,
        SQUARE.to_vec(),
        "each group keeps its first vertex's position"
    );
    assert_manifold(&out);
    let too_small = run(
        &m,
        &CleanOptions {
            weld_tolerance: Some(1e-8),
            ..CleanOptions::default()
        },
    )
    .1;
    assert_eq!(too_small.vertices_welded, 0);

    // chains weld: 0 - 0.9 t - 1.8 t are one group although the ends are 1.8 t apart
    let chain = [
        [0.0, 0.0, 0.0],
        [0.9, 0.0, 0.0],
        [1.8, 0.0, 0.0],
        [5.0, 0.0, 0.0],
        [5.0, 5.0, 0.0],
    ];
    let m = mesh(&chain, &[[0, 3, 4], [1, 3, 4], [2, 3, 4]]);
    let (out, report) = run(
        &m,
        &CleanOptions {
            weld_tolerance: Some(1.0),
            ..CleanOptions::default()
        },
    );
    assert_eq!(report.vertices_welded, 2);
    assert_eq!(report.duplicate_faces_removed, 2);
    assert_eq!(out.triangles.len(), 1);
}

#[test]
fn welding_everything_leaves_no_faces() {
    let m = mesh(&SQUARE, &[[0, 1, 2], [2, 1, 3]]);
    let result = clean(
        &m,
        &CleanOptions {
            weld_tolerance: Some(10.0),
            ..CleanOptions::default()
        },
    );
    assert!(matches!(result, Err(Error::NoFaces { .. })), "{result:?}");
}
