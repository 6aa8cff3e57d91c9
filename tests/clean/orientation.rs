//! Orientation: flipped faces, open components, inward closed ones, a Möbius band.

use crate::{assert_manifold, flipped, hexagon, mesh, mobius, run, same_oriented, signed_volume, SQUARE};
use holefill::{CleanOptions, HalfEdgeMesh, NonManifoldPolicy};

fn tetrahedron() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let p = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    // outward normals
    let t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    (p, t)
}

#[test]
fn flipped_neighbour_is_fixed() {
    let m = mesh(&SQUARE, &[[0, 1, 2], [1, 2, 3]]);
    assert!(
        HalfEdgeMesh::build(&m, NonManifoldPolicy::Reject).is_err(),
        "input is inconsistent"
    );
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.faces_flipped, 1);
    assert_eq!(out.triangles.len(), 2);
    // a tie keeps the first face's orientation
    assert!(same_oriented(out.triangles[0], [0, 1, 2]));
    assert!(same_oriented(out.triangles[1], [2, 1, 3]));
    let he = assert_manifold(&out);
    assert_eq!(he.boundary_loops().len(), 1);
}

#[test]
fn open_component_follows_its_majority() {
    // the first two faces of six are flipped; the search starts at the first, so the
    // majority rule has to turn its result around
    let (p, t) = hexagon();
    let mut m = t.clone();
    m[0] = flipped(m[0]);
    m[1] = flipped(m[1]);
    let (out, report) = run(&mesh(&p, &m), &CleanOptions::default());
    assert_eq!(report.faces_flipped, 2);
    for (a, b) in out.triangles.iter().zip(&t) {
        assert!(same_oriented(*a, *b));
    }
    assert_manifold(&out);
}

#[test]
fn inward_tetrahedron_is_turned_outward() {
    let (p, t) = tetrahedron();
    let inward: Vec<[u32; 3]> = t.iter().map(|&t| flipped(t)).collect();
    let m = mesh(&p, &inward);
    assert!(signed_volume(&m) < 0.0);
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.faces_flipped, 4);
    assert!((signed_volume(&out) - 1.0 / 6.0).abs() < 1e-12);
    let he = assert_manifold(&out);
    assert!(he.boundary_loops().is_empty());

    // three of four faces inward: the majority would keep them, the volume rule does not
    let mut mixed = inward.clone();
    mixed[0] = t[0];
    let (out, report) = run(&mesh(&p, &mixed), &CleanOptions::default());
    assert_eq!(report.faces_flipped, 3);
    assert!(signed_volume(&out) > 0.0);
    assert_manifold(&out);

    // an outward one is left alone
    let (out, report) = run(&mesh(&p, &t), &CleanOptions::default());
    assert_eq!(report.faces_flipped, 0);
    assert_eq!(out, mesh(&p, &t));
}

#[test]
fn mobius_band_is_cut_only_when_asked() {
    let (p, t) = mobius(12);
    let m = mesh(&p, &t);
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.non_orientable_edges, 1);
    assert_eq!(report.faces_removed_non_orientable, 1);
    assert_eq!(out.triangles.len(), t.len() - 1);
    assert_manifold(&out);

    let keep = CleanOptions {
        remove_non_orientable: false,
        ..CleanOptions::default()
    };
    let (out, report) = run(&m, &keep);
    assert_eq!(report.non_orientable_edges, 1);
    assert_eq!(report.faces_removed_non_orientable, 0);
    assert_eq!(out.triangles.len(), t.len());
    assert!(
        HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject).is_err(),
        "a Möbius band has no orientation"
    );

    let (out, report) = run(&m, &CleanOptions::non_destructive());
    assert_eq!(
        (report.non_orientable_edges, out.triangles.len()),
        (1, t.len())
    );
}
