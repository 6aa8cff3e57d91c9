//! Patch geometry: fairing (implicit, harmonic, biharmonic) and refinement, on a sphere, a
//! plane and holes cut from the closed shared models.

mod common;

use std::collections::HashMap;

use common::{cut_disc, icosphere, manifold_version, shared_model};
use glam::DVec3;
use holefill::fair::{fair_patch, Fairing};
use holefill::fill::{afm::advancing_front, cdt, fill_holes, FillOptions};
use holefill::{detect_holes, HalfEdgeMesh, Hole, Mesh, NonManifoldPolicy, Patch};

/// A flat `n × n` grid of unit squares in the plane z = 0, each square cut along a
/// diagonal that alternates, so that the grid has no preferred direction.
fn grid(n: usize) -> Mesh {
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push([i as f64, j as f64, 0.0]);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            } else {
                triangles.push([a, b, d]);
                triangles.push([b, c, d]);
            }
        }
    }
    Mesh::new(positions, triangles).unwrap()
}

/// The hole that is not the outer border (the only hole of a cut closed mesh).
fn cut_hole(he: &HalfEdgeMesh, closed: bool) -> Hole {
    let holes = detect_holes(he);
    if closed {
        assert_eq!(holes.len(), 1);
        holes.into_iter().next().unwrap()
    } else {
        holes.into_iter().find(|h| !h.is_outer_border).unwrap()
    }
}

fn point(he: &HalfEdgeMesh, patch: &Patch, v: u32) -> DVec3 {
    let nb = patch.boundary.len() as u32;
    if v < nb {
        he.position(patch.boundary[v as usize])
    } else {
        DVec3::from_array(patch.interior[(v - nb) as usize])
    }
}

/// A 5 % hole in a sphere of radius 2, filled by the advancing front.
fn sphere_with_patch() -> (Mesh, HalfEdgeMesh, Hole, Patch) {
    let sphere = icosphere(4, 2.0);
    let cut = cut_disc(&sphere, 77, 0.05, &[]).expect("a disc cuts from the sphere");
    let he = HalfEdgeMesh::build(&cut, NonManifoldPolicy::Split).unwrap();
    let hole = cut_hole(&he, true);
    let patch = advancing_front(&he, &hole, false).expect("the front fills the cap");
    assert!(!patch.interior.is_empty());
    (cut, he, hole, patch)
}

#[test]
fn biharmonic_and_triharmonic_fairing_restore_a_sphere_cap_within_one_percent() {
    let (_, he, hole, patch) = sphere_with_patch();
    let radial_error = |p: &Patch| {
        p.interior
            .iter()
            .map(|p| (DVec3::from_array(*p).length() - 2.0).abs() / 2.0)
            .fold(0.0, f64::max)
    };
    let before = radial_error(&patch);
    for fairing in [Fairing::Biharmonic, Fairing::Triharmonic, Fairing::Auto] {
        let faired = fair_patch(&he, &hole, &patch, fairing).unwrap();
        assert_eq!(faired.boundary, patch.boundary);
        assert_eq!(faired.triangles, patch.triangles);
        let worst = radial_error(&faired);
        eprintln!(
            "sphere cap, {}: worst radial error {before:.4} before, {worst:.5} after fairing",
            fairing.name()
        );
        assert!(worst < 0.01, "{}: worst radial error {worst}", fairing.name());
    }
}

#[test]
fn every_fairing_keeps_a_planar_hole_planar() {
    let plane = grid(24);
    let seed = 2 * (12 * 24 + 12);
    let cut = cut_disc(&plane, seed, 0.06, &[]).expect("a disc cuts from the grid");
    let he = HalfEdgeMesh::build(&cut, NonManifoldPolicy::Split).unwrap();
    let hole = cut_hole(&he, false);
    let patch = cdt(&he, &hole).expect("cdt fills a planar hole");
    assert!(!patch.interior.is_empty(), "cdt adds interior points");
    // lift the new vertices off the plane: the membrane and the thin plate put them back
    let mut lifted = patch.clone();
    for (k, p) in lifted.interior.iter_mut().enumerate() {
        p[2] = 0.3 + 0.01 * k as f64;
    }
    let height = |p: &Patch| p.interior.iter().map(|p| p[2].abs()).fold(0.0, f64::max);
    for fairing in [Fairing::Harmonic, Fairing::Biharmonic, Fairing::Triharmonic] {
        let z = height(&fair_patch(&he, &hole, &lifted, fairing).unwrap());
        assert!(z < 1e-9, "{}: off the plane by {z}", fairing.name());
    }
    // implicit fairing is a flow of finite time: it keeps a planar patch planar
    for fairing in Fairing::ALL {
        let faired = fair_patch(&he, &hole, &patch, fairing).unwrap();
        let z = height(&faired);
        assert!(z < 1e-9, "{}: off the plane by {z}", fairing.name());
        let (lo, hi) = (-1e-9, 24.0 + 1e-9);
        assert!(faired
            .interior
            .iter()
            .all(|p| p[0] > lo && p[0] < hi && p[1] > lo && p[1] < hi));
    }
}

#[test]
fn fairing_moves_only_new_vertices_and_keeps_the_triangles() {
    let (cut, he, hole, patch) = sphere_with_patch();
    let positions_before = he.positions().to_vec();
    for fairing in Fairing::ALL {
        let faired = fair_patch(&he, &hole, &patch, fairing).unwrap();
        assert_eq!(faired.boundary, patch.boundary, "{}", fairing.name());
        assert_eq!(faired.triangles, patch.triangles, "{}", fairing.name());
        assert_eq!(faired.interior.len(), patch.interior.len());
        assert!(faired
            .interior
            .iter()
            .all(|p| p.iter().all(|c| c.is_finite())));
        // every loop vertex keeps its place: the patch refers to it by id only
        for t in &faired.triangles {
            for &v in t {
                if (v as usize) < faired.boundary.len() {
                    assert_eq!(
                        point(&he, &faired, v).to_array(),
                        cut.positions[faired.boundary[v as usize] as usize]
                    );
                }
            }
        }
    }
    assert_eq!(he.positions(), &positions_before[..]);
    assert_eq!(
        fair_patch(&he, &hole, &patch, Fairing::None).unwrap(),
        patch
    );
}

#[test]
fn fairing_declines_a_patch_of_another_hole() {
    let (_, he, hole, patch) = sphere_with_patch();
    let mut wrong = patch.clone();
    wrong.boundary.rotate_left(1);
    assert!(fair_patch(&he, &hole, &wrong, Fairing::Biharmonic).is_err());
    let mut broken = patch.clone();
    broken.triangles[0][0] = 1_000_000;
    assert!(fair_patch(&he, &hole, &broken, Fairing::Harmonic).is_err());
    let mut nan = patch;
    nan.interior[0][1] = f64::NAN;
    assert!(fair_patch(&he, &hole, &nan, Fairing::Implicit).is_err());
}

#[test]
fn fairing_holes_in_the_shared_models_gives_finite_patches() {
    for name in ["spot.obj", "fandisk.obj"] {
        let Some(model) = shared_model(name) else {
            return;
        };
        let cut = cut_disc(&model, 1234, 0.05, &[]).expect("disc cuts");
        let he = HalfEdgeMesh::build(&cut, NonManifoldPolicy::Split).unwrap();
        let hole = cut_hole(&he, true);
        let patch = advancing_front(&he, &hole, false).expect("afm fills");
        for fairing in Fairing::ALL {
            let faired = fair_patch(&he, &hole, &patch, fairing)
                .unwrap_or_else(|d| panic!("{name} {}: {}", fairing.name(), d.reason));
            assert!(faired
                .interior
                .iter()
                .all(|p| p.iter().all(|c| c.is_finite())));
        }
    }
}

/// Minimum angle (degrees) of a triangle.
fn min_angle(p: [DVec3; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let (u, v) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            u.cross(v).length().atan2(u.dot(v)).to_degrees()
        })
        .fold(180.0, f64::min)
}

/// The 5th percentile of the minimum angles of the patch's triangles, and the mean length
/// of its edges that are not loop edges.
fn patch_quality(he: &HalfEdgeMesh, patch: &Patch) -> (f64, f64) {
    let mut angles: Vec<f64> = patch
        .triangles
        .iter()
        .map(|t| min_angle(t.map(|v| point(he, patch, v))))
        .collect();
    angles.sort_by(f64::total_cmp);
    let p5 = angles[(angles.len() as f64 * 0.05) as usize];
    let nb = patch.boundary.len() as u32;
    let mut edges: Vec<(u32, u32)> = patch
        .triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .filter(|&(a, b)| !(a < nb && b < nb && (a + 1) % nb == b))
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let mean = edges
        .iter()
        .map(|&(a, b)| (point(he, patch, a) - point(he, patch, b)).length())
        .sum::<f64>()
        / edges.len().max(1) as f64;
    (p5, mean)
}

/// A disc of `share` of the area cut from `model` (trying seeds until the cut is a disc),
/// with its one hole.
fn cut_model(model: &Mesh, share: f64, seed: usize) -> Option<(Mesh, Hole)> {
    let cut = (0..40).find_map(|k| cut_disc(model, seed + 7919 * k, share, &[]))?;
    let he = HalfEdgeMesh::build(&cut, NonManifoldPolicy::Split).unwrap();
    let holes = detect_holes(&he);
    (holes.len() == 1).then(|| (cut, holes.into_iter().next().unwrap()))
}

/// The patch of hole 0 in the output of `fill_holes` on a mesh with one hole.
fn stitched_patch(input: &Mesh, output: &Mesh, hole: &Hole) -> Patch {
    let n = input.positions.len() as u32;
    let loop_index: HashMap<u32, u32> = hole
        .vertices
        .iter()
        .enumerate()
        .map(|(i, &v)| (v, i as u32))
        .collect();
    let nb = hole.vertices.len() as u32;
    Patch {
        boundary: hole.vertices.clone(),
        interior: output.positions[input.positions.len()..].to_vec(),
        triangles: output.triangles[input.triangles.len()..]
            .iter()
            .map(|t| t.map(|v| if v < n { loop_index[&v] } else { nb + v - n }))
            .collect(),
    }
}

fn assert_closed_manifold(output: &Mesh, what: &str) {
    let he = HalfEdgeMesh::build(output, NonManifoldPolicy::Reject)
        .unwrap_or_else(|e| panic!("{what}: not manifold: {e}"));
    assert!(he.boundary_loops().is_empty(), "{what}: not closed");
}

#[test]
fn the_default_pipeline_restores_a_sphere_cap() {
    let sphere = icosphere(4, 2.0);
    let cut = cut_disc(&sphere, 77, 0.05, &[]).unwrap();
    let (out, report) = fill_holes(&cut, &FillOptions::default()).unwrap();
    assert_eq!(report.filled(), 1);
    let h = &report.holes[0];
    assert!(
        h.refined && matches!(h.fairing, Fairing::Triharmonic | Fairing::Biharmonic),
        "{h:?}"
    );
    assert_closed_manifold(&out, "sphere");
    let worst = out.positions[cut.positions.len()..]
        .iter()
        .map(|p| (DVec3::from_array(*p).length() - 2.0).abs() / 2.0)
        .fold(0.0, f64::max);
    assert!(worst < 0.01, "worst radial error {worst}");
}

#[test]
fn refinement_never_touches_original_edges_or_vertices() {
    let sphere = icosphere(3, 1.0);
    let mut cases = vec![("sphere".to_string(), cut_model(&sphere, 0.08, 5).unwrap())];
    for name in ["spot.obj", "fandisk.obj"] {
        if let Some(model) = shared_model(name) {
            let model = manifold_version(&common::compact(&model));
            cases.push((name.to_string(), cut_model(&model, 0.05, 99).unwrap()));
        }
    }
    for (name, (cut, hole)) in cases {
        for fairing in [Fairing::None, Fairing::Biharmonic, Fairing::Triharmonic] {
            let options = FillOptions {
                fairing,
                ..FillOptions::default()
            };
            let (out, report) = fill_holes(&cut, &options).unwrap();
            assert_eq!(report.filled(), 1, "{name}");
            assert!(report.holes[0].refined, "{name}: {:?}", report.holes[0]);
            assert_eq!(&out.positions[..cut.positions.len()], &cut.positions[..]);
            assert_eq!(&out.triangles[..cut.triangles.len()], &cut.triangles[..]);
            assert_closed_manifold(&out, &name);
            // every loop edge is still one edge, closed by exactly one new triangle
            let patch = stitched_patch(&cut, &out, &hole);
            let nb = hole.vertices.len() as u32;
            for i in 0..nb {
                let covering = patch
                    .triangles
                    .iter()
                    .filter(|t| (0..3).any(|k| t[k] == i && t[(k + 1) % 3] == (i + 1) % nb))
                    .count();
                assert_eq!(covering, 1, "{name}: loop edge {i}");
            }
        }
    }
}

#[test]
fn refined_patches_match_the_ring_density_with_good_angles() {
    for (m, name) in ["spot.obj", "cow.obj", "homer.obj", "fandisk.obj"]
        .into_iter()
        .enumerate()
    {
        let Some(model) = shared_model(name) else {
            return;
        };
        let model = manifold_version(&common::compact(&model));
        let mut angles = Vec::new();
        for (s, share) in [0.01, 0.03, 0.05, 0.10, 0.15].into_iter().enumerate() {
            let (cut, hole) = cut_model(&model, share, 1000 * m + 31 * s)
                .unwrap_or_else(|| panic!("{name}: no cut of {share}"));
            let (out, report) = fill_holes(&cut, &FillOptions::default()).unwrap();
            if report.filled() != 1 {
                eprintln!("{name} {share}: left open ({:?})", report.holes[0].status);
                continue;
            }
            let h = &report.holes[0];
            let patch = stitched_patch(&cut, &out, &hole);
            let he = HalfEdgeMesh::build(&cut, NonManifoldPolicy::Split).unwrap();
            let (p5, mean) = patch_quality(&he, &patch);
            let ratio = mean / hole.ring_mean_edge_length;
            eprintln!(
                "{name} {share}: {} edges, +{} vertices, refined {}, {}, p5 {p5:.1}°, edge ratio {ratio:.3} {:?}",
                hole.edge_count(),
                patch.interior.len(),
                h.refined,
                h.fairing.name(),
                h.shape_note
            );
            assert!(h.refined, "{name} {share}: not refined: {:?}", h.shape_note);
            assert!(
                (0.8..=1.25).contains(&ratio),
                "{name} {share}: patch/ring edge length ratio {ratio}"
            );
            angles.extend(
                patch
                    .triangles
                    .iter()
                    .map(|t| min_angle(t.map(|v| point(&he, &patch, v)))),
            );
        }
        angles.sort_by(f64::total_cmp);
        let p5 = angles[angles.len() / 20];
        eprintln!("{name}: p5 of the new triangles' minimum angles {p5:.1}°");
        assert!(p5 >= 25.0, "{name}: p5 of minimum angles {p5}");
    }
}

#[test]
fn the_pipeline_is_deterministic_across_thread_counts() {
    let sphere = icosphere(3, 1.0);
    let a = cut_disc(&sphere, 3, 0.04, &[]).unwrap();
    let he = HalfEdgeMesh::build(&a, NonManifoldPolicy::Split).unwrap();
    assert_eq!(detect_holes(&he).len(), 1);
    let run = |threads| {
        fill_holes(
            &a,
            &FillOptions {
                threads: Some(threads),
                ..FillOptions::default()
            },
        )
        .unwrap()
        .0
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn invalid_density_is_an_error() {
    let sphere = icosphere(2, 1.0);
    let cut = cut_disc(&sphere, 3, 0.05, &[]).unwrap();
    for density in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let options = FillOptions {
            density,
            ..FillOptions::default()
        };
        assert!(fill_holes(&cut, &options).is_err(), "density {density}");
    }
    let coarse = FillOptions {
        density: 2.0,
        ..FillOptions::default()
    };
    let (fine_out, _) = fill_holes(&cut, &FillOptions::default()).unwrap();
    let (coarse_out, _) = fill_holes(&cut, &coarse).unwrap();
    assert!(coarse_out.positions.len() < fine_out.positions.len());
}

