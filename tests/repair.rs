//! `repair` (issue #12): on the real shared models and on generated meshes with planted
//! self-intersections the result is closed, manifold, consistently oriented and free of
//! self-intersections (exact test of every pair that a grid broad phase does not rule
//! out), and every original face that takes no part in an intersection is kept but for
//! those the report counts.

mod common;

use std::collections::{HashMap, HashSet};

use common::{icosphere, pseudo_random, shared_model};
use glam::DVec3;
use holefill::intersect::{triangles_intersect_shared, Aabb};
use holefill::{
    detect_holes, repair, HalfEdgeMesh, Mesh, NonManifoldPolicy, RepairOptions, RepairReport,
    INVALID,
};

/// Every intersecting pair `(f, g)`, `f < g`: the faces are put in the cells of a uniform
/// grid that their boxes overlap (cells of twice the mean box size), and every two faces
/// sharing a cell are tested with the exact predicates. Independent of the library's
/// bounding-volume hierarchy.
fn intersecting_pairs(m: &Mesh) -> Vec<(u32, u32)> {
    let point = |v: u32| DVec3::from_array(m.positions[v as usize]);
    let tri = |f: usize| m.triangles[f].map(point);
    let boxes: Vec<Aabb> = (0..m.triangles.len()).map(|f| Aabb::of_points(&tri(f))).collect();
    let mean = boxes.iter().map(|b| (b.max - b.min).max_element()).sum::<f64>() / boxes.len() as f64;
    let cell = 2.0 * mean.max(1e-12);
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (f, b) in boxes.iter().enumerate() {
        let lo = (b.min / cell).floor();
        let hi = (b.max / cell).floor();
        for x in lo.x as i64..=hi.x as i64 {
            for y in lo.y as i64..=hi.y as i64 {
                for z in lo.z as i64..=hi.z as i64 {
                    grid.entry([x, y, z]).or_default().push(f as u32);
                }
            }
        }
    }
    let mut pairs = HashSet::new();
    for faces in grid.values() {
        for (i, &f) in faces.iter().enumerate() {
            for &g in &faces[i + 1..] {
                let (f, g) = (f.min(g), f.max(g));
                if boxes[f as usize].overlaps(&boxes[g as usize])
                    && !pairs.contains(&(f, g))
                    && triangles_intersect_shared(tri(f as usize), m.triangles[f as usize], tri(g as usize), m.triangles[g as usize])
                {
                    pairs.insert((f, g));
                }
            }
        }
    }
    let mut pairs: Vec<(u32, u32)> = pairs.into_iter().collect();
    pairs.sort_unstable();
    pairs
}

/// A face as the sorted input vertex ids of its corners (`None` where one is new).
fn key(t: [u32; 3], map: impl Fn(u32) -> u32) -> Option<[u32; 3]> {
    let mut k = t.map(map);
    k.sort_unstable();
    (!k.contains(&INVALID)).then_some(k)
}

/// Checks the promises of `repair`: the result is closed (but for outer borders with
/// `keep_borders`), manifold, oriented and has no intersecting face pair; every input face
/// that intersects no other is in the output (by its input vertices) unless counted as
/// removed for widening, inside a part or by the cleaning; the report adds up.
fn assert_repaired(input: &Mesh, out: &Mesh, report: &RepairReport, keep_borders: bool, what: &str) {
    assert!(report.is_clean(), "{what}: left {:?}", report.left);
    let he = HalfEdgeMesh::build(out, NonManifoldPolicy::Reject)
        .unwrap_or_else(|e| panic!("{what}: not manifold or not oriented: {e}"));
    he.check_invariants().unwrap_or_else(|e| panic!("{what}: {e}"));
    let open: Vec<usize> = detect_holes(&he)
        .iter()
        .filter(|h| !(keep_borders && h.is_outer_border))
        .map(|h| h.edge_count())
        .collect();
    assert!(open.is_empty(), "{what}: holes of {open:?} edges left");
    let pairs = intersecting_pairs(out);
    assert!(pairs.is_empty(), "{what}: {} intersecting pairs, e.g. {:?}", pairs.len(), &pairs[..pairs.len().min(3)]);
    assert_eq!(report.vertex_map.len(), out.positions.len(), "{what}: vertex map");
    for (v, &w) in report.vertex_map.iter().enumerate() {
        if w != INVALID {
            assert_eq!(out.positions[v], input.positions[w as usize], "{what}: original vertex {w} moved");
        }
    }
    let kept: HashSet<[u32; 3]> = out.triangles.iter().filter_map(|&t| key(t, |v| report.vertex_map[v as usize])).collect();
    // faces that touch at a pinch vertex intersect once it is split, as the cleaning does
    let split = HalfEdgeMesh::build(input, NonManifoldPolicy::Split).unwrap();
    let faces: Vec<[u32; 3]> = (0..split.n_faces() as u32).map(|f| split.face_vertices(f)).collect();
    let split_mesh = Mesh::new(split.positions().to_vec(), faces).unwrap();
    let mut intersecting = vec![false; input.triangles.len()];
    for (f, g) in intersecting_pairs(&split_mesh) {
        intersecting[split.input_face(f) as usize] = true;
        intersecting[split.input_face(g) as usize] = true;
    }
    let mut missing_apart = HashSet::new();
    for (f, &t) in input.triangles.iter().enumerate() {
        let Some(k) = key(t, |v| v) else { continue };
        if k[0] != k[1] && k[1] != k[2] && !intersecting[f] && !kept.contains(&k) {
            missing_apart.insert(k);
        }
    }
    let c = &report.clean;
    let cleaning = c.faces_removed_for_illegal_edges + c.faces_removed_non_orientable + c.faces_removed_small_components;
    assert!(
        missing_apart.len() <= report.faces_removed_widening + report.faces_removed_inside + cleaning,
        "{what}: {} faces that intersect nothing are gone, {} counted",
        missing_apart.len(),
        report.faces_removed_widening + report.faces_removed_inside + cleaning
    );
    assert_eq!(
        report.faces_removed,
        report.faces_removed_intersecting + report.faces_removed_widening + report.faces_removed_inside,
        "{what}: removed faces add up"
    );
    eprintln!(
        "{what}: {} -> {} faces, {} intersecting pairs, removed {} ({} intersecting, {} widening, {} in {} inside pieces; {:.3}% of the area), {} rounds, {} holes filled, {:.3}s {:?}",
        input.triangles.len(), out.triangles.len(), report.intersecting_pairs, report.faces_removed,
        report.faces_removed_intersecting, report.faces_removed_widening, report.faces_removed_inside,
        report.pieces_removed_inside, 100.0 * report.area_removed_share, report.rounds, report.holes_filled, report.seconds,
        report.stages
    );
}

/// The shared real models (open scans with holes, pierced loops and own intersections)
/// repair to clean solids.
#[test]
fn real_models_repair_to_closed_manifold_meshes_without_self_intersections() {
    for name in ["stanford-bunny.obj", "teapot.obj", "suzanne.obj", "beetle.obj", "alligator.obj", "woody.obj"] {
        let Some(model) = shared_model(name) else { return };
        let (out, report) = repair(&model, &RepairOptions::default()).unwrap();
        assert_repaired(&model, &out, &report, false, name);
    }
}

/// Two icospheres, the second pushed halfway through the first.
fn sphere_through_sphere() -> Mesh {
    let a = icosphere(3, 1.0);
    let mut positions = a.positions.clone();
    let mut triangles = a.triangles.clone();
    let base = positions.len() as u32;
    positions.extend(a.positions.iter().map(|p| [p[0] + 1.2, p[1] + 0.05, p[2] + 0.03]));
    triangles.extend(a.triangles.iter().map(|t| t.map(|v| v + base)));
    Mesh::new(positions, triangles).unwrap()
}

/// An icosphere whose cap beyond x = 0.6 is turned by 150° about the line x = 0.6, y = 0
/// (along z): the flap folds back over the sphere and into it.
fn folded_flap() -> Mesh {
    let mut m = icosphere(3, 1.0);
    let (s, c) = 150f64.to_radians().sin_cos();
    for p in &mut m.positions {
        if p[0] > 0.6 {
            let (x, y) = (p[0] - 0.6, p[1]);
            p[0] = 0.6 + c * x - s * y;
            p[1] = s * x + c * y;
        }
    }
    m
}

/// An icosphere and a second shell of it, each vertex at 0.97 of the radius plus noise of
/// up to ±0.05, so that it lies inside but pokes through in places.
fn duplicated_shell() -> Mesh {
    let a = icosphere(3, 1.0);
    let mut state = 3u64;
    let mut positions = a.positions.clone();
    let mut triangles = a.triangles.clone();
    let base = positions.len() as u32;
    positions.extend(a.positions.iter().map(|p| {
        let r = 0.97 + 0.1 * ((pseudo_random(&mut state) >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
        p.map(|c| c * r)
    }));
    triangles.extend(a.triangles.iter().map(|t| t.map(|v| v + base)));
    Mesh::new(positions, triangles).unwrap()
}

/// Planted intersections repair to clean solids: a sphere pushed through another, a folded
/// flap, a duplicated inner shell that pokes through the outer one.
#[test]
fn planted_intersections_are_resolved() {
    for (what, m) in [
        ("sphere through sphere", sphere_through_sphere()),
        ("folded flap", folded_flap()),
        ("duplicated shell", duplicated_shell()),
    ] {
        assert!(!intersecting_pairs(&m).is_empty(), "{what}: nothing planted");
        let (out, report) = repair(&m, &RepairOptions::default()).unwrap();
        assert_repaired(&m, &out, &report, false, what);
        assert!(report.faces_removed > 0, "{what}: nothing removed");
    }
}

/// A clean closed mesh comes back as it is, and an open one with `keep_borders` keeps its
/// outer border.
#[test]
fn a_clean_mesh_is_left_alone_and_borders_are_kept_on_request() {
    let sphere = icosphere(2, 1.0);
    let (out, report) = repair(&sphere, &RepairOptions::default()).unwrap();
    assert_eq!(out, sphere);
    assert_eq!((report.faces_removed, report.holes_filled, report.rounds), (0, 0, 0));
    // a hemisphere: its rim is the outer border
    let hemi = Mesh::new(
        sphere.positions.clone(),
        sphere.triangles.iter().copied().filter(|t| t.iter().all(|&v| sphere.positions[v as usize][2] > -0.01)).collect(),
    )
    .unwrap();
    let options = RepairOptions { keep_borders: true, ..RepairOptions::default() };
    let (out, report) = repair(&hemi, &options).unwrap();
    assert_repaired(&hemi, &out, &report, true, "hemisphere, borders kept");
    assert_eq!(detect_holes(&HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject).unwrap()).len(), 1);
    let (out, report) = repair(&hemi, &RepairOptions::default()).unwrap();
    assert_repaired(&hemi, &out, &report, false, "hemisphere");
    assert!(repair(&hemi, &RepairOptions { threads: Some(0), ..RepairOptions::default() }).is_err());
}

/// A closed inverted pyramid whose flat top square is made of two halves meeting at a seam
/// along y = 0: the lower half has an extra vertex `e` on the seam, moved 0.01 onto the
/// upper half's side and 0.0002 above the top, so the lower half's faces at `e` pass just
/// over the upper half's face without touching it. The seam is open between the halves: a
/// 3-edge hole whose one closing triangle would lie folded onto that face.
fn seam_with_a_folded_gap() -> Mesh {
    let positions = vec![
        [-1.0, 0.0, 0.0],   // 0 p0, on the seam
        [1.0, 0.0, 0.0],    // 1 p1, on the seam
        [1.0, 1.0, 0.0],    // 2
        [-1.0, 1.0, 0.0],   // 3
        [-1.0, -1.0, 0.0],  // 4
        [1.0, -1.0, 0.0],   // 5
        [0.0, 0.0, -1.0],   // 6 apex below
        [0.0, 0.01, 0.0002], // 7 e, the lower half's extra seam vertex
    ];
    let triangles = vec![
        // upper half of the top, then the lower half (with e), facing +z
        [1, 2, 3], [1, 3, 0],
        [0, 4, 7], [4, 5, 7], [5, 1, 7],
        // the sides, down to the apex
        [2, 1, 6], [1, 5, 6], [5, 4, 6], [4, 0, 6], [0, 3, 6], [3, 2, 6],
    ];
    Mesh::new(positions, triangles).unwrap()
}

/// Issue #12's seam case: `fill` declines the 3-edge hole at the seam and says why (its
/// triangle folds onto the face beside it); `repair` closes it by widening the hole.
#[test]
fn a_three_edge_hole_folded_onto_its_neighbour_closes_in_repair() {
    let m = seam_with_a_folded_gap();
    assert!(intersecting_pairs(&m).is_empty(), "the seam is planted without intersections");
    let (_, fill) = holefill::fill_holes(&m, &holefill::FillOptions::default()).unwrap();
    assert_eq!(fill.holes.len(), 1);
    match &fill.holes[0].status {
        holefill::HoleStatus::LeftOpen { reason } => assert!(reason.contains("fold"), "{reason}"),
        other => panic!("the folded 3-edge hole was filled: {other:?}"),
    }
    let (out, report) = repair(&m, &RepairOptions::default()).unwrap();
    assert_repaired(&m, &out, &report, false, "seam with a folded gap");
    assert!(report.faces_removed_widening > 0 && report.holes_filled > 0, "{report:?}");
}
