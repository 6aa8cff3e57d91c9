//! The options: what the non-destructive cleaning keeps, invalid options refused, the presets.

use crate::{hexagon, mesh, mobius, run, SQUARE};
use holefill::{clean, CleanOptions, Error};

#[test]
fn non_destructive_keeps_every_proper_face_and_vertex() {
    let (hp, ht) = hexagon();
    let mut fin = (hp.clone(), ht.clone());
    fin.0.push([0.5, 0.0, 1.0]);
    fin.1.push([1, 0, 7]);
    let bow_tie = (
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [-1.0, -1.0, 0.0],
        ],
        vec![[0, 1, 2], [0, 3, 4]],
    );
    let mut small = (
        SQUARE.to_vec(),
        vec![[0, 1, 2], [1, 2, 3], [2, 1, 3], [3, 3, 1]],
    );
    small.0.extend([
        [5.0, 5.0, 5.0],
        [5.1, 5.0, 5.0],
        [5.0, 5.1, 5.0],
        [9.0, 9.0, 9.0],
    ]);
    small.1.push([4, 5, 6]);
    for (p, t) in [fin, bow_tie, mobius(8), small] {
        let m = mesh(&p, &t);
        let (out, report) = run(&m, &CleanOptions::non_destructive());
        assert_eq!(
            out.triangles.len(),
            t.len() - report.degenerate_faces_removed - report.duplicate_faces_removed
        );
        assert_eq!(out.positions, p, "no vertex is dropped, moved or added");
    }
}

#[test]
fn invalid_options_are_refused() {
    let m = mesh(&SQUARE, &[[0, 1, 2]]);
    for options in [
        CleanOptions {
            weld_tolerance: Some(-1e-9),
            ..CleanOptions::default()
        },
        CleanOptions {
            weld_tolerance: Some(f64::NAN),
            ..CleanOptions::default()
        },
        CleanOptions {
            weld_tolerance: Some(f64::INFINITY),
            ..CleanOptions::default()
        },
        CleanOptions {
            min_component_area_ratio: Some(1.5),
            ..CleanOptions::default()
        },
        CleanOptions {
            min_component_area_ratio: Some(-0.1),
            ..CleanOptions::default()
        },
        CleanOptions {
            min_component_area_ratio: Some(f64::NAN),
            ..CleanOptions::default()
        },
    ] {
        assert!(
            matches!(options.validate(), Err(Error::InvalidOption { .. })),
            "{options:?}"
        );
        assert!(
            matches!(clean(&m, &options), Err(Error::InvalidOption { .. })),
            "{options:?}"
        );
    }
    assert!(CleanOptions::default().validate().is_ok());
    assert!(CleanOptions::non_destructive().validate().is_ok());
}

#[test]
fn default_and_non_destructive_presets() {
    let d = CleanOptions::default();
    assert_eq!(d.weld_tolerance, Some(0.0));
    assert_eq!(d.min_component_area_ratio, None);
    assert!(d.remove_degenerate_faces && d.remove_duplicate_faces && d.resolve_illegal_edges);
    assert!(d.fix_orientation && d.remove_non_orientable);
    assert!(d.split_nonmanifold_vertices && d.remove_unreferenced_vertices);
    let n = CleanOptions::non_destructive();
    assert_eq!(n.weld_tolerance, Some(0.0));
    assert!(n.remove_degenerate_faces && n.remove_duplicate_faces && n.fix_orientation);
    assert!(
        !n.resolve_illegal_edges
            && !n.remove_non_orientable
            && n.min_component_area_ratio.is_none()
    );
    assert!(!n.split_nonmanifold_vertices && !n.remove_unreferenced_vertices);
}
