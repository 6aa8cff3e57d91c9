//! Values for new vertices (harmonic interpolation, normals, patch borders) and the maps
//! of the cleaning, which attributes follow.

mod common;

use common::{cut_disc, icosphere, shared_model};
use glam::DVec3;
use holefill::attributes::{area_weighted_normals, harmonic_interpolation, patch_borders};
use holefill::fill::{fill_holes, FillOptions};
use holefill::{clean_with_maps, detect_holes, CleanOptions, Error, HalfEdgeMesh, Mesh, NonManifoldPolicy};

/// An icosphere with a disc of about `share` of its area cut away, filled: the filled
/// mesh and the number of vertices and faces before the fill.
fn filled_sphere(share: f64) -> (Mesh, usize, usize) {
    let sphere = icosphere(3, 1.0);
    let cut = cut_disc(&sphere, 17, share, &[]).expect("a disc can be cut");
    let (filled, report) = fill_holes(&cut, &FillOptions::default()).expect("fill succeeds");
    assert_eq!(report.filled(), 1);
    (filled, cut.positions.len(), cut.triangles.len())
}

#[test]
fn harmonic_interpolation_keeps_fixed_values_and_stays_within_their_range() {
    let (mesh, n0, _) = filled_sphere(0.08);
    let n = mesh.positions.len();
    assert!(n > n0, "the patch has new vertices");
    let fixed: Vec<bool> = (0..n).map(|v| v < n0).collect();
    // three channels: a linear function, a wave and a constant; free slots hold garbage
    let mut values = Vec::with_capacity(3 * n);
    for (v, p) in mesh.positions.iter().enumerate() {
        if v < n0 {
            values.extend([p[0] + 2.0 * p[1], (3.0 * p[2]).sin(), 0.25]);
        } else {
            values.extend([1e300, f64::NAN, -7.0]);
        }
    }
    let out = harmonic_interpolation(&mesh, &fixed, &values, 3).unwrap();
    assert_eq!(&out[..3 * n0], &values[..3 * n0], "fixed values change");
    for c in 0..3 {
        let fixed_values: Vec<f64> = (0..n0).map(|v| values[3 * v + c]).collect();
        let lo = fixed_values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = fixed_values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        for v in n0..n {
            let x = out[3 * v + c];
            assert!(x.is_finite() && x >= lo - 1e-12 && x <= hi + 1e-12, "channel {c} vertex {v}: {x} outside [{lo}, {hi}]");
        }
    }
    for v in n0..n {
        assert!((out[3 * v + 2] - 0.25).abs() < 1e-12, "a constant is not reproduced");
    }
}

#[test]
fn harmonic_interpolation_reproduces_linear_functions_on_a_plane() {
    // a 6 x 6 grid in the plane, the inner 4 x 4 vertices free; its diagonals are opposite
    // right angles (weight 0, raised to the small floor), so linear precision holds to
    // about that floor
    let mut positions = Vec::new();
    for j in 0..6 {
        for i in 0..6 {
            positions.push([i as f64, 1.5 * j as f64, 0.0]);
        }
    }
    let mut triangles = Vec::new();
    for j in 0..5u32 {
        for i in 0..5u32 {
            let v = 6 * j + i;
            triangles.push([v, v + 1, v + 7]);
            triangles.push([v, v + 7, v + 6]);
        }
    }
    let mesh = Mesh::new(positions.clone(), triangles).unwrap();
    let fixed: Vec<bool> = (0..36).map(|v| v % 6 == 0 || v % 6 == 5 || !(6..30).contains(&v)).collect();
    let values: Vec<f64> = positions.iter().map(|p| 0.5 + 3.0 * p[0] - 2.0 * p[1]).collect();
    let out = harmonic_interpolation(&mesh, &fixed, &values, 1).unwrap();
    for v in 0..36 {
        assert!((out[v] - values[v]).abs() < 1e-5, "vertex {v}: {} vs {}", out[v], values[v]);
    }
}

#[test]
fn harmonic_interpolation_refuses_bad_input() {
    let mesh = Mesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [5.0, 5.0, 0.0], [6.0, 5.0, 0.0], [5.0, 6.0, 0.0]],
        vec![[0, 1, 2], [3, 4, 5]],
    )
    .unwrap();
    let values = [1.0; 6];
    // the second triangle has no fixed vertex: no value can reach it
    let stranded = harmonic_interpolation(&mesh, &[true, true, false, false, false, false], &values, 1);
    assert!(matches!(stranded, Err(Error::Attributes(ref m)) if m.contains("no path")), "{stranded:?}");
    assert!(matches!(harmonic_interpolation(&mesh, &[true; 5], &values, 1), Err(Error::Attributes(_))));
    assert!(matches!(harmonic_interpolation(&mesh, &[true; 6], &values, 2), Err(Error::Attributes(_))));
    let mut nan = values;
    nan[0] = f64::NAN;
    let one_free = [true, true, false, true, true, true];
    assert!(matches!(harmonic_interpolation(&mesh, &one_free, &nan, 1), Err(Error::Attributes(ref m)) if m.contains("non-finite")));
    // a non-finite value that no free vertex sees does not matter
    let mut far = values;
    far[4] = f64::NAN;
    assert!((harmonic_interpolation(&mesh, &one_free, &far, 1).unwrap()[2] - 1.0).abs() < 1e-12);
    // nothing free: the values come back as they are
    assert_eq!(harmonic_interpolation(&mesh, &[true; 6], &values, 1).unwrap(), values.to_vec());
}

#[test]
fn normals_of_a_sphere_point_outward() {
    let (mesh, _, _) = filled_sphere(0.05);
    for (p, n) in mesh.positions.iter().zip(area_weighted_normals(&mesh)) {
        let (p, n) = (DVec3::from_array(*p), DVec3::from_array(n));
        assert!((n.length() - 1.0).abs() < 1e-12);
        assert!(n.dot(p.normalize()) > 0.9, "normal {n} at {p}");
    }
}

#[test]
fn patch_borders_are_the_hole_loops() {
    let Some(bunny) = shared_model("stanford-bunny.obj") else { return };
    let he = HalfEdgeMesh::build(&bunny, NonManifoldPolicy::Split).unwrap();
    let holes: Vec<_> = detect_holes(&he).into_iter().collect();
    let options = FillOptions { fairing: holefill::Fairing::Harmonic, ..FillOptions::default() };
    let (filled, report) = fill_holes(&bunny, &options).unwrap();
    let (n0, m0) = (bunny.positions.len(), bunny.triangles.len());
    let borders = patch_borders(&filled, n0, m0).unwrap();
    assert_eq!(borders.face_patch.len(), filled.triangles.len() - m0);
    let patches = borders.face_patch.iter().max().map_or(0, |&p| p as usize + 1);
    assert_eq!(patches, report.filled(), "one patch per filled hole");
    // each patch's border vertices are exactly one filled hole's loop
    let mut loops: Vec<Vec<u32>> = holes
        .iter()
        .zip(&report.holes)
        .filter(|(_, r)| r.new_faces > 0)
        .map(|(h, _)| {
            let mut v = h.vertices.clone();
            v.sort_unstable();
            v
        })
        .collect();
    loops.sort();
    let mut found: Vec<Vec<u32>> = (0..patches as u32)
        .map(|p| {
            let mut v: Vec<u32> = borders.border.iter().filter(|b| b.0 == p).map(|b| b.1).collect();
            v.dedup();
            v
        })
        .collect();
    found.sort();
    assert_eq!(found, loops);
    // every border corner is a corner of an original face at that vertex
    for &(_, v, c) in &borders.border {
        assert!((c as usize) < 3 * m0);
        assert_eq!(filled.triangles[c as usize / 3][c as usize % 3], v);
    }
}

/// The output of a cleaning is the input seen through its maps: every output vertex has
/// its input vertex's position, bit for bit, and every output face has its input face's
/// corner positions, in the order `flipped` says.
fn assert_maps_hold(input: &Mesh, options: &CleanOptions) {
    let (out, report, maps) = clean_with_maps(input, options).unwrap();
    assert_eq!(maps.vertex.len(), out.positions.len());
    assert_eq!(maps.face.len(), out.triangles.len());
    assert_eq!(maps.flipped.len(), out.triangles.len());
    assert_eq!(maps.flipped.iter().filter(|&&f| f).count(), report.faces_flipped);
    for (v, &i) in maps.vertex.iter().enumerate() {
        assert_eq!(out.positions[v], input.positions[i as usize], "vertex {v}");
    }
    for (f, (&i, &flip)) in maps.face.iter().zip(&maps.flipped).enumerate() {
        let order = if flip { [0, 2, 1] } else { [0, 1, 2] };
        let source = input.triangles[i as usize];
        for k in 0..3 {
            assert_eq!(
                out.positions[out.triangles[f][k] as usize],
                input.positions[source[order[k]] as usize],
                "face {f} corner {k}"
            );
        }
    }
    let mut faces = maps.face.clone();
    faces.sort_unstable();
    faces.dedup();
    assert_eq!(faces.len(), maps.face.len(), "an input face is used twice");
}

#[test]
fn clean_maps_lead_back_to_the_input() {
    // a bow tie (pinch vertex split), a flipped face with duplicated corners, a degenerate
    // and a duplicate face
    let crafted = Mesh::new(
        vec![
            [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [9.0, 9.0, 9.0],
        ],
        vec![[0, 1, 2], [4, 5, 3], [0, 6, 7], [0, 0, 1], [2, 1, 0], [0, 7, 6]],
    )
    .unwrap();
    for options in [CleanOptions::default(), CleanOptions::non_destructive()] {
        assert_maps_hold(&crafted, &options);
    }
    let (_, report, _) = clean_with_maps(&crafted, &CleanOptions::default()).unwrap();
    assert!(report.vertices_added_by_split > 0 && report.vertices_welded > 0 && report.faces_flipped > 0);
    let Some(dir) = common::shared_models_dir() else { return };
    for name in ["beetle.obj", "suzanne.obj", "teapot.obj", "spot.obj"] {
        // as the file stores it, without welding: cleaning welds, splits and flips
        let raw = common::parse_obj(&std::fs::read_to_string(dir.join(name)).unwrap());
        for options in [CleanOptions::default(), CleanOptions::non_destructive()] {
            assert_maps_hold(&raw, &options);
        }
    }
}
