//! Non-manifold edges (fins, three faces on an edge, faces on two such edges) and vertices
//! (bow ties).

use crate::{assert_manifold, hexagon, mesh, run, same_oriented};
use holefill::{CleanOptions, HalfEdgeMesh, NonManifoldPolicy};

#[test]
fn fin_on_an_edge_is_removed() {
    // a fin (apex 7) stands on the spoke 0-1 of a hexagonal fan; it comes first and runs
    // 0-1 the same way as the fan's last face, so neither face order nor orientation
    // favours the fan: only the size of the fin's piece says that the fin must go
    let (mut p, mut t) = hexagon();
    p.push([0.5, 0.0, 1.0]);
    t.insert(0, [1, 0, 7]);
    let m = mesh(&p, &t);
    assert!(HalfEdgeMesh::build(&m, NonManifoldPolicy::Reject).is_err());
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.illegal_edges, 1);
    assert_eq!(report.faces_removed_for_illegal_edges, 1);
    assert_eq!(report.components, 1);
    assert_eq!(report.manifold_components, 2);
    assert_eq!(out.triangles.len(), 6);
    assert_eq!(out.positions.len(), 7, "the fin's apex is dropped");
    assert!(out.triangles.iter().all(|t| t.iter().all(|&v| v < 7)));
    assert_manifold(&out);
}

#[test]
fn three_faces_on_one_edge_keep_an_opposite_pair() {
    // three lone triangles on the edge 0-1: two run it 0->1, one 1->0
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let t = [[0, 1, 2], [0, 1, 3], [1, 0, 4]];
    let (out, report) = run(&mesh(&p, &t), &CleanOptions::default());
    assert_eq!(
        (report.illegal_edges, report.faces_removed_for_illegal_edges),
        (1, 1)
    );
    assert_eq!(out.triangles.len(), 2);
    assert_eq!(
        report.faces_flipped, 0,
        "the pair kept already runs the edge both ways"
    );
    assert_manifold(&out);
}

#[test]
fn face_on_two_illegal_edges_goes_first() {
    // edges 0-1 and 0-2 have three faces each; face 2 sits on both
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.5, -1.0, 0.0],
        [-1.0, 0.5, 0.0],
        [0.3, 0.3, 1.0],
        [0.6, 0.0, 1.0],
        [0.0, 0.6, -1.0],
    ];
    let t = [[0, 3, 1], [2, 4, 0], [0, 1, 2], [1, 0, 6], [0, 2, 7]];
    let (out, report) = run(&mesh(&p, &t), &CleanOptions::default());
    assert_eq!(report.illegal_edges, 2);
    assert_eq!(report.faces_removed_for_illegal_edges, 1);
    assert!(!out
        .triangles
        .iter()
        .any(|t| same_oriented(*t, [0, 1, 2]) || same_oriented(*t, [0, 2, 1])));
    assert_manifold(&out);
}

#[test]
fn bow_tie_vertex_is_split() {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 0.0, 0.0],
        [-1.0, -1.0, 0.0],
    ];
    let m = mesh(&p, &[[0, 1, 2], [0, 3, 4]]);
    assert!(HalfEdgeMesh::build(&m, NonManifoldPolicy::Reject).is_err());
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.components, 2);
    assert_eq!(report.nonmanifold_vertices_split, 1);
    assert_eq!(report.vertices_added_by_split, 1);
    assert_eq!(out.positions.len(), 6);
    assert_eq!(
        out.positions[5], p[0],
        "the copy has the pinch vertex's position"
    );
    assert_eq!(out.triangles, vec![[0, 1, 2], [5, 3, 4]]);
    let he = assert_manifold(&out);
    assert_eq!(he.boundary_loops().len(), 2);
}
