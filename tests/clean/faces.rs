//! Faces removed: duplicate and degenerate faces, small components by area ratio.

use crate::{assert_manifold, mesh, run, SQUARE};
use holefill::CleanOptions;

#[test]
fn duplicate_and_degenerate_faces_are_removed() {
    let t = [
        [0, 1, 2],
        [2, 0, 1],
        [0, 2, 1],
        [0, 0, 1],
        [1, 3, 3],
        [2, 1, 3],
        [3, 1, 2],
    ];
    let (out, report) = run(&mesh(&SQUARE, &t), &CleanOptions::default());
    assert_eq!(report.degenerate_faces_removed, 2);
    assert_eq!(report.duplicate_faces_removed, 3);
    assert_eq!(
        out.triangles,
        vec![[0, 1, 2], [2, 1, 3]],
        "the first of each set stays"
    );
    assert_manifold(&out);
}

#[test]
fn small_components_are_removed_by_area_ratio() {
    // a unit square (area 1) and a far triangle of area 0.005
    let mut p = SQUARE.to_vec();
    p.extend([[5.0, 5.0, 5.0], [5.1, 5.0, 5.0], [5.0, 5.1, 5.0]]);
    let m = mesh(&p, &[[0, 1, 2], [2, 1, 3], [4, 5, 6]]);
    let with = |ratio| CleanOptions {
        min_component_area_ratio: ratio,
        ..CleanOptions::default()
    };

    let (out, report) = run(&m, &with(Some(0.01)));
    assert_eq!(
        (
            report.components,
            report.components_removed,
            report.faces_removed_small_components
        ),
        (2, 1, 1)
    );
    assert_eq!(out.triangles, vec![[0, 1, 2], [2, 1, 3]]);
    assert_eq!(out.positions.len(), 4);

    for ratio in [None, Some(0.001), Some(0.0)] {
        let (out, report) = run(&m, &with(ratio));
        assert_eq!(
            (report.components_removed, out.triangles.len()),
            (0, 3),
            "{ratio:?}"
        );
    }
    // ratio 1 keeps only the largest, never everything
    let (out, _) = run(&m, &with(Some(1.0)));
    assert_eq!(out.triangles.len(), 2);
}
