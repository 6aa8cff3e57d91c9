//! Fills of the shared models: every hole of the open ones, and holes cut from the closed
//! ones, filled cleanly or declined with a reason.

use crate::{common, stitch};
use glam::DVec3;
use holefill::fill::afm::*;
use holefill::{detect_holes, HalfEdgeMesh, Mesh, NonManifoldPolicy};

/// Fills every hole of a shared model with AFM and EAFM and checks that each filled hole
/// is closed (manifold, oriented, one loop fewer) without new self-intersections; returns
/// per method the edge counts and reasons of the declined holes.
fn fill_shared_model(name: &str) -> Option<Vec<Vec<(usize, String)>>> {
    let mesh = common::shared_model(name)?;
    let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap();
    let holes = detect_holes(&he);
    let before = holefill::self_intersections(&mesh).len();
    let mut out = Vec::new();
    for eafm in [false, true] {
        let mut filled = mesh.clone();
        let (mut closed, mut declined) = (0, Vec::new());
        for hole in &holes {
            match advancing_front(&he, hole, eafm) {
                Ok(patch) => {
                    assert_eq!(patch.boundary, hole.vertices);
                    filled = stitch(&filled, &patch);
                    closed += 1;
                }
                Err(d) => declined.push((hole.edge_count(), d.reason)),
            }
        }
        let after = HalfEdgeMesh::build(&filled, NonManifoldPolicy::Split).unwrap();
        after.check_invariants().unwrap();
        assert!(
            after.report().is_manifold() || !he.report().is_manifold(),
            "{name}: filling made the mesh non-manifold"
        );
        assert_eq!(
            after.boundary_loops().len(),
            holes.len() - closed,
            "{name}: every filled hole is closed"
        );
        let intersections = holefill::self_intersections(&filled).len();
        eprintln!(
            "{name} {}: {} holes ({} edges), {closed} filled, declined {declined:?}, \
             self-intersections {before} -> {intersections}",
            if eafm { "eafm" } else { "afm" },
            holes.len(),
            holes.iter().map(|h| h.edge_count()).sum::<usize>(),
        );
        assert_eq!(intersections, before, "{name}: no new self-intersection");
        out.push(declined);
    }
    Some(out)
}

#[test]
fn declines_the_border_of_the_flat_woody_sheet() {
    // woody.obj lies in the plane z = 0: its only loop is the outer border of a flat
    // sheet, and a patch over it could only cover the sheet from behind
    let Some(declined) = fill_shared_model("woody.obj") else {
        return;
    };
    for d in declined {
        assert_eq!(d.len(), 1);
        assert!(d[0].1.contains("folds back"), "{}", d[0].1);
    }
}

#[test]
fn fills_the_holes_of_the_bunny() {
    let Some(declined) = fill_shared_model("stanford-bunny.obj") else {
        return;
    };
    assert!(declined.iter().all(|d| d.is_empty()), "{declined:?}");
}

/// Removes the faces nearest (by centroid) to a vertex until `fraction` of the area is
/// gone: a disc-like hole (sometimes with small extra loops where it meets thin parts).
fn cut_disc(mesh: &Mesh, seed: u32, fraction: f64) -> Mesh {
    let total: f64 = (0..mesh.triangles.len())
        .map(|f| mesh.triangle_area(f))
        .sum();
    let centre = mesh.point(seed);
    let mut order: Vec<(f64, usize)> = (0..mesh.triangles.len())
        .map(|f| {
            let c = mesh.triangles[f]
                .iter()
                .map(|&v| mesh.point(v))
                .sum::<DVec3>()
                / 3.0;
            ((c - centre).length(), f)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut removed, mut cut) = (0.0, vec![false; mesh.triangles.len()]);
    for &(_, f) in &order {
        if removed > fraction * total {
            break;
        }
        removed += mesh.triangle_area(f);
        cut[f] = true;
    }
    let kept = (0..mesh.triangles.len())
        .filter(|&f| !cut[f])
        .map(|f| mesh.triangles[f])
        .collect();
    Mesh::new(mesh.positions.clone(), kept).unwrap()
}

#[test]
fn cut_holes_in_closed_models_fill_cleanly_or_decline() {
    // issue 3's acceptance for one method: every hole is filled closed, manifold and
    // without new self-intersections, or declined with a reason
    let (mut filled_holes, mut all_holes) = (0, 0);
    for name in [
        "spot.obj",
        "cow.obj",
        "homer.obj",
        "fandisk.obj",
        "rocker-arm.obj",
    ] {
        let Some(mesh) = common::shared_model(name) else {
            return;
        };
        let before = holefill::self_intersections(&mesh).len();
        for (k, fraction) in [0.01, 0.03, 0.05, 0.10, 0.15].into_iter().enumerate() {
            let seed = ((k * 7919 + 13) % mesh.positions.len()) as u32;
            let holed = cut_disc(&mesh, seed, fraction);
            let he = HalfEdgeMesh::build(&holed, NonManifoldPolicy::Split).unwrap();
            let loops_before = he.boundary_loops().len();
            let holes = detect_holes(&he);
            for eafm in [false, true] {
                let mut filled = holed.clone();
                let mut declined = Vec::new();
                let mut closed = 0;
                for hole in &holes {
                    all_holes += 1;
                    match advancing_front(&he, hole, eafm) {
                        Ok(patch) => {
                            filled = stitch(&filled, &patch);
                            closed += 1;
                        }
                        Err(d) => {
                            declined.push(format!("{} edges: {}", hole.edge_count(), d.reason))
                        }
                    }
                }
                filled_holes += closed;
                let after = HalfEdgeMesh::build(&filled, NonManifoldPolicy::Split).unwrap();
                after.check_invariants().unwrap();
                assert_eq!(
                    after.report().is_manifold(),
                    he.report().is_manifold(),
                    "{name} {fraction}"
                );
                assert_eq!(
                    after.boundary_loops().len(),
                    loops_before - closed,
                    "{name} {fraction}"
                );
                let intersections = holefill::self_intersections(&filled).len();
                assert!(
                    intersections <= before,
                    "{name} {fraction}: {before} -> {intersections}"
                );
                if !declined.is_empty() {
                    eprintln!(
                        "{name} {:.0} % {}: declined {declined:?}",
                        100.0 * fraction,
                        if eafm { "eafm" } else { "afm" }
                    );
                }
            }
        }
    }
    eprintln!("cut holes: {filled_holes} of {all_holes} filled");
    // measured: 52 of 70; the rest are loops that do not project onto their plane (the
    // split method's holes) or surfaces that curl under the hole's plane
    assert!(
        filled_holes * 10 >= all_holes * 7,
        "at least 70 % of the cut holes fill"
    );
}
