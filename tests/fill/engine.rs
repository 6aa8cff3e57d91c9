//! The engine on holes cut from the closed shared models with every method, its thread
//! count, the holes it excludes, and the patches it refuses (crossing the mesh, pinches).

use crate::common::{self, cut_disc, euler_characteristic, manifold_version, pseudo_random, shared_model};
use crate::{assert_closed_clean, grid_with_hole};
use holefill::fill::{fill_holes, FillOptions};
use holefill::{detect_holes, self_intersections, FillMethod, HalfEdgeMesh, HoleStatus, Mesh, NonManifoldPolicy};

const CLOSED_MODELS: [&str; 5] = [
    "spot.obj",
    "cow.obj",
    "homer.obj",
    "fandisk.obj",
    "rocker-arm.obj",
];
const SHARES: [f64; 5] = [0.01, 0.03, 0.05, 0.10, 0.15];
const METHODS: [FillMethod; 6] = [
    FillMethod::Cdt,
    FillMethod::Split,
    FillMethod::MinWeight,
    FillMethod::Afm,
    FillMethod::Eafm,
    FillMethod::Auto,
];

#[test]
fn cut_holes_in_closed_models() {
    let mut table = String::new();
    for name in CLOSED_MODELS {
        let Some(model) = shared_model(name) else {
            return;
        };
        let model = manifold_version(&common::compact(&model));
        let he = HalfEdgeMesh::build(&model, NonManifoldPolicy::Reject)
            .expect("closed model is manifold");
        assert!(he.boundary_loops().is_empty(), "{name} is closed");
        let euler = euler_characteristic(&model);
        // keep the cuts away from the model's own self-intersections (cow.obj has some): a
        // face that pierces the surface there would pierce any patch too
        let mut keep_away = vec![false; model.positions.len()];
        for (f, g) in self_intersections(&model) {
            for v in model.triangles[f as usize]
                .iter()
                .chain(&model.triangles[g as usize])
            {
                keep_away[*v as usize] = true;
            }
        }
        let mut state = 0x9e37_79b9_7f4a_7c15u64 ^ name.len() as u64;
        let mut counts = [(0usize, 0usize); METHODS.len()];
        for share in SHARES {
            let cut = (0..40)
                .find_map(|_| {
                    cut_disc(
                        &model,
                        pseudo_random(&mut state) as usize,
                        share,
                        &keep_away,
                    )
                })
                .unwrap_or_else(|| panic!("{name}: no disc-shaped cut of {share}"));
            let holes = detect_holes(&HalfEdgeMesh::build(&cut, NonManifoldPolicy::Split).unwrap());
            assert_eq!(
                holes.len(),
                1,
                "{name}: the cut leaves one hole (a handle is not a hole)"
            );
            for (m, &method) in METHODS.iter().enumerate() {
                let options = FillOptions {
                    method,
                    ..FillOptions::default()
                };
                let (out, report) = fill_holes(&cut, &options).unwrap();
                assert_eq!(report.holes.len(), 1);
                let what = format!("{name} {share} {}", method.name());
                match &report.holes[0].status {
                    HoleStatus::Filled => {
                        assert_clean_fill(&cut, &out, euler, &what);
                        counts[m].0 += 1;
                    }
                    HoleStatus::LeftOpen { reason } => {
                        assert!(!reason.is_empty());
                        assert_eq!(
                            out, cut,
                            "{what}: a declined fill leaves the mesh as it was"
                        );
                        assert_ne!(
                            method,
                            FillMethod::Auto,
                            "{what}: auto left the hole open: {reason}"
                        );
                        counts[m].1 += 1;
                    }
                    HoleStatus::Excluded { reason } => panic!("{what}: excluded: {reason}"),
                }
            }
            eprintln!("{name} {share}: hole of {} edges", holes[0].edge_count());
        }
        table.push_str(&format!("{name}:"));
        for (m, method) in METHODS.iter().enumerate() {
            table.push_str(&format!(
                " {} {}/{}",
                method.name(),
                counts[m].0,
                counts[m].1
            ));
        }
        table.push('\n');
    }
    eprintln!("filled/declined per method:\n{table}");
}

fn assert_clean_fill(cut: &Mesh, out: &Mesh, euler: i64, what: &str) {
    assert_closed_clean(cut, out, euler, what);
}

#[test]
fn output_does_not_depend_on_thread_count() {
    let Some(model) = shared_model("stanford-bunny.obj") else {
        return;
    };
    let one = fill_holes(
        &model,
        &FillOptions {
            threads: Some(1),
            ..FillOptions::default()
        },
    )
    .unwrap();
    let two = fill_holes(
        &model,
        &FillOptions {
            threads: Some(2),
            ..FillOptions::default()
        },
    )
    .unwrap();
    assert_eq!(one.0, two.0);
    let methods = |r: &holefill::FillReport| {
        r.holes
            .iter()
            .map(|h| (h.method, h.status.clone()))
            .collect::<Vec<_>>()
    };
    assert_eq!(methods(&one.1), methods(&two.1));
    assert!(fill_holes(
        &model,
        &FillOptions {
            threads: Some(0),
            ..FillOptions::default()
        }
    )
    .is_err());
}

#[test]
fn excluded_holes_stay_open_and_are_listed() {
    let m = grid_with_hole(6, |i, j| (2..4).contains(&i) && (2..4).contains(&j));
    let (out, report) = fill_holes(
        &m,
        &FillOptions {
            max_hole_edges: Some(10),
            ..FillOptions::default()
        },
    )
    .unwrap();
    // the inner hole has 8 edges, the border 24
    assert_eq!(report.filled(), 1);
    assert_eq!(report.excluded(), 1);
    assert!(out.triangles.len() > m.triangles.len());
    let (_, report) = fill_holes(
        &m,
        &FillOptions {
            max_hole_diameter: Some(1.0),
            ..FillOptions::default()
        },
    )
    .unwrap();
    assert_eq!(report.excluded(), 2);
    let (_, report) = fill_holes(
        &m,
        &FillOptions {
            holes: Some(vec![]),
            ..FillOptions::default()
        },
    )
    .unwrap();
    assert_eq!(report.excluded(), 2);
    let json = report.to_json();
    assert!(json.contains("\"status\":\"excluded\""), "{json}");
    assert!(fill_holes(
        &m,
        &FillOptions {
            max_hole_diameter: Some(f64::NAN),
            ..FillOptions::default()
        }
    )
    .is_err());
}

#[test]
fn a_patch_that_would_cross_the_mesh_is_refused() {
    // a square hole in a grid with a spike through it, longer than any inflated patch is
    // high (the loop's radius): every fill would be pierced
    let mut m = grid_with_hole(6, |i, j| (2..4).contains(&i) && (2..4).contains(&j));
    let base = m.positions.len() as u32;
    m.positions
        .extend([[3.0, 3.0, -3.0], [3.2, 3.0, 3.0], [3.0, 3.2, 3.0]]);
    m.triangles.push([base, base + 1, base + 2]);
    for method in [
        FillMethod::Cdt,
        FillMethod::MinWeight,
        FillMethod::Split,
        FillMethod::Auto,
    ] {
        let (out, report) = fill_holes(
            &m,
            &FillOptions {
                method,
                keep_borders: true,
                ..FillOptions::default()
            },
        )
        .unwrap();
        let inner = report.holes.iter().find(|h| h.boundary_edges == 8).unwrap();
        assert!(
            matches!(inner.status, HoleStatus::LeftOpen { .. }),
            "{}: {:?}",
            method.name(),
            inner.status
        );
        assert_eq!(out, m);
    }
}

#[test]
fn holes_meeting_at_a_pinch_vertex_fill_to_a_manifold() {
    // two square holes of the grid touch at the vertex (2, 2): it has two fans of faces
    let m = grid_with_hole(5, |i, j| (i, j) == (1, 1) || (i, j) == (2, 2));
    let he = HalfEdgeMesh::build(&m, NonManifoldPolicy::Split).unwrap();
    assert_eq!(he.report().nonmanifold_vertices, 1);
    let holes = detect_holes(&he);
    assert_eq!(holes.iter().filter(|h| !h.is_outer_border).count(), 2);
    for method in [FillMethod::Auto, FillMethod::Cdt, FillMethod::MinWeight] {
        let options = FillOptions {
            method,
            keep_borders: true,
            ..FillOptions::default()
        };
        let (out, report) = fill_holes(&m, &options).unwrap();
        assert_eq!(report.filled(), 2, "{}: {:?}", method.name(), report.holes);
        let filled = HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject)
            .expect("pinch closed into one fan");
        filled.check_invariants().unwrap();
        assert_eq!(
            filled.boundary_loops().len(),
            1,
            "only the kept outer border"
        );
        assert!(self_intersections(&out).is_empty());
    }
}
