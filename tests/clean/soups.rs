//! Random triangle soups: manifold results, reports that add up, brute-force checks of
//! duplicates and welding, idempotence.

use crate::directed_edges_unique;
use holefill::{clean, CleanOptions, CleanReport, Error, HalfEdgeMesh, Mesh, NonManifoldPolicy};
use proptest::prelude::*;

fn soup() -> impl Strategy<Value = Mesh> {
    (3usize..24).prop_flat_map(|n| {
        let positions = prop::collection::vec(prop::array::uniform3(0u8..3), n);
        let triangles = prop::collection::vec(prop::array::uniform3(0..n as u32), 1..48);
        (positions, triangles).prop_map(|(p, t)| Mesh {
            positions: p.into_iter().map(|c| c.map(|x| x as f64 * 0.5)).collect(),
            triangles: t,
        })
    })
}

fn report_adds_up(m: &Mesh, out: &Mesh, r: &CleanReport) {
    assert_eq!(
        (r.input_faces, r.output_faces, r.output_vertices),
        (m.triangles.len(), out.triangles.len(), out.positions.len())
    );
    let removed = r.degenerate_faces_removed
        + r.duplicate_faces_removed
        + r.faces_removed_for_illegal_edges
        + r.faces_removed_non_orientable
        + r.faces_removed_small_components;
    assert_eq!(out.triangles.len(), m.triangles.len() - removed);
    assert_eq!(
        out.positions.len(),
        m.positions.len() + r.vertices_added_by_split - r.unreferenced_vertices_removed
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn random_soups_clean_to_manifolds(m in soup(), tolerance in prop::sample::select(vec![0.0, 0.6, 1.0])) {
        for options in [
            CleanOptions { weld_tolerance: Some(tolerance), ..CleanOptions::default() },
            CleanOptions { min_component_area_ratio: Some(0.3), ..CleanOptions::default() },
        ] {
            match clean(&m, &options) {
                Ok((out, report)) => {
                    report_adds_up(&m, &out, &report);
                    let he = HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject);
                    prop_assert!(he.is_ok(), "{:?} -> {:?}: {:?}", m, out, he.err());
                    let he = he.unwrap();
                    prop_assert!(he.check_invariants().is_ok(), "{:?}", he.check_invariants());
                    prop_assert!(directed_edges_unique(&out));
                    prop_assert_eq!(report.output_vertices, he.n_vertices());
                }
                Err(e) => prop_assert!(matches!(e, Error::NoFaces { .. }), "{:?}", e),
            }
        }
    }

    #[test]
    fn non_destructive_only_drops_degenerate_and_duplicate_faces(m in soup()) {
        match clean(&m, &CleanOptions::non_destructive()) {
            Ok((out, r)) => {
                report_adds_up(&m, &out, &r);
                prop_assert_eq!(out.triangles.len(), m.triangles.len() - r.degenerate_faces_removed - r.duplicate_faces_removed);
                prop_assert_eq!(&out.positions, &m.positions);
            }
            Err(e) => prop_assert!(matches!(e, Error::NoFaces { .. }), "{:?}", e),
        }
    }

    #[test]
    fn duplicate_faces_match_brute_force(m in soup(), keep_degenerate in any::<bool>()) {
        let options = CleanOptions {
            weld_tolerance: None,
            weld_only_joining_edges: false,
            remove_degenerate_faces: !keep_degenerate,
            remove_duplicate_faces: true,
            resolve_illegal_edges: false,
            fix_orientation: false,
            remove_non_orientable: false,
            min_component_area_ratio: None,
            split_nonmanifold_vertices: false,
            remove_unreferenced_vertices: false,
        };
        let key = |t: &[u32; 3]| {
            let mut k = *t;
            k.sort_unstable();
            k
        };
        // the first face of each vertex set stays, in order
        let mut seen = std::collections::HashSet::new();
        let expected: Vec<[u32; 3]> = m
            .triangles
            .iter()
            .filter(|t| keep_degenerate || (t[0] != t[1] && t[1] != t[2] && t[2] != t[0]))
            .filter(|t| seen.insert(key(t)))
            .copied()
            .collect();
        match clean(&m, &options) {
            Ok((out, _)) => prop_assert_eq!(out.triangles, expected),
            Err(e) => prop_assert!(matches!(e, Error::NoFaces { .. }) && expected.is_empty(), "{:?}", e),
        }
    }

    #[test]
    fn any_options_give_a_valid_mesh(m in soup(), flags in prop::array::uniform9(any::<bool>()), weld in 0usize..3) {
        let options = CleanOptions {
            weld_tolerance: [None, Some(0.0), Some(0.5)][weld],
            weld_only_joining_edges: flags[8],
            remove_degenerate_faces: flags[0],
            remove_duplicate_faces: flags[1],
            resolve_illegal_edges: flags[2],
            fix_orientation: flags[3],
            remove_non_orientable: flags[4],
            min_component_area_ratio: flags[5].then_some(0.5),
            split_nonmanifold_vertices: flags[6],
            remove_unreferenced_vertices: flags[7],
        };
        match clean(&m, &options) {
            Ok((out, report)) => {
                prop_assert!(out.validate().is_ok());
                report_adds_up(&m, &out, &report);
                // these four steps alone make any soup manifold and oriented
                if options.resolve_illegal_edges
                    && options.fix_orientation
                    && options.remove_non_orientable
                    && options.split_nonmanifold_vertices
                {
                    let he = HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject);
                    prop_assert!(he.is_ok(), "{:?} {:?} -> {:?}", options, m, he.err());
                    prop_assert!(he.unwrap().check_invariants().is_ok());
                }
            }
            Err(e) => prop_assert!(matches!(e, Error::NoFaces { .. }), "{:?}", e),
        }
    }

    #[test]
    fn tolerance_welding_matches_brute_force(
        points in prop::collection::vec(prop::array::uniform3(0.0f64..1.0), 3..60),
        tolerance in 0.01f64..0.4,
    ) {
        // one face so that the mesh is valid; kept even if it degenerates
        let m = Mesh::new(points.clone(), vec![[0, 1, 2]]).unwrap();
        let options = CleanOptions {
            weld_tolerance: Some(tolerance),
            remove_degenerate_faces: false,
            ..CleanOptions::default()
        };
        let (_, report) = clean(&m, &options).unwrap();
        // groups of the graph "at most `tolerance` apart", by repeated relabelling
        let n = points.len();
        let mut group: Vec<usize> = (0..n).collect();
        let close = |a: usize, b: usize| {
            let d: f64 = (0..3).map(|k| (points[a][k] - points[b][k]).powi(2)).sum();
            d <= tolerance * tolerance
        };
        let mut changed = true;
        while changed {
            changed = false;
            for a in 0..n {
                for b in 0..n {
                    if close(a, b) && group[b] < group[a] {
                        group[a] = group[b];
                        changed = true;
                    }
                }
            }
        }
        let groups = (0..n).filter(|&v| group[v] == v).count();
        prop_assert_eq!(report.vertices_welded, n - groups);
    }

    #[test]
    fn cleaning_is_idempotent(m in soup()) {
        if let Ok((once, _)) = clean(&m, &CleanOptions::default()) {
            let (twice, r) = clean(&once, &CleanOptions::default()).expect("a clean mesh cleans");
            prop_assert_eq!(&twice, &once);
            prop_assert_eq!(r.faces_flipped + r.faces_removed_for_illegal_edges + r.faces_removed_non_orientable, 0);
        }
    }
}
