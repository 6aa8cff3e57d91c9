//! The shape of a patch: inflated over an object in the hole, a pillow behind a flat or a
//! wavy sheet, and a hole given up when every shape crosses the parts in its opening.

use crate::common::wavy::{wave, wavy_sheet};
use crate::{assert_closed_clean, grid_with_hole, mesh};
use glam::DVec3;
use holefill::fill::{fill_holes, FillOptions};
use holefill::{self_intersections, FillMethod, HalfEdgeMesh, HoleStatus, Mesh, NonManifoldPolicy};

/// The positions of the faces `out` adds to `input`'s.
fn new_points(input: &Mesh, out: &Mesh) -> Vec<DVec3> {
    out.triangles[input.triangles.len()..]
        .iter()
        .flatten()
        .map(|&v| DVec3::from_array(out.positions[v as usize]))
        .collect()
}

#[test]
fn a_patch_bulges_over_an_object_sitting_in_the_hole() {
    // a closed tetrahedron in the middle of a 4 × 4 square hole, reaching 0.3 above and
    // below the grid: every flat patch crosses it, a dome outward clears it
    let mut m = grid_with_hole(8, |i, j| (2..6).contains(&i) && (2..6).contains(&j));
    let base = m.positions.len() as u32;
    m.positions.extend([
        [4.0, 4.0, 0.3],
        [3.6, 3.7, -0.3],
        [4.4, 3.7, -0.3],
        [4.0, 4.5, -0.3],
    ]);
    for t in [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]] {
        m.triangles.push(t.map(|k| base + k));
    }
    let options = FillOptions {
        keep_borders: true,
        ..FillOptions::default()
    };
    let (out, report) = fill_holes(&m, &options).unwrap();
    let inner = report.holes.iter().find(|h| h.boundary_edges == 16).unwrap();
    assert_eq!(inner.status, HoleStatus::Filled, "{:?}", inner.tried);
    let note = inner.shape_note.as_deref().unwrap_or("");
    assert!(note.contains("inflated outward"), "{note}");
    // every plain attempt declined, then the inflated ones until the one used (last): each
    // method at most once of each kind
    let used = inner.tried.last().unwrap();
    assert!(used.inflated && used.declined.is_none(), "{:?}", inner.tried);
    assert_eq!(Some(used.method), inner.method);
    let first_inflated = inner.tried.iter().position(|a| a.inflated).unwrap();
    assert!(inner.tried[..first_inflated].iter().all(|a| a.declined.is_some()));
    assert!(inner.tried[first_inflated..].iter().all(|a| a.inflated));
    let mut kinds: Vec<(FillMethod, bool)> = inner.tried.iter().map(|a| (a.method, a.inflated)).collect();
    kinds.sort_by_key(|&(m, i)| (m.name(), i));
    kinds.dedup();
    assert_eq!(kinds.len(), inner.tried.len(), "{:?}", inner.tried);
    let json = report.to_json();
    assert!(json.contains("\"attempt\":\"inflated\",\"declined\":null"), "{json}");
    assert!(json.contains("\"attempt\":\"plain\""), "{json}");
    assert!(self_intersections(&out).is_empty());
    assert_eq!(&out.triangles[..m.triangles.len()], &m.triangles[..]);
    let he = HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject).expect("manifold, oriented");
    he.check_invariants().unwrap();
    assert_eq!(he.boundary_loops().len(), 1, "only the kept outer border");
    // the dome rises to the grid's front (+z, the way the hole's patch faces) above the
    // tetrahedron, and no higher than the largest inflation (the loop's radius)
    let radius = (16.0 / std::f64::consts::PI).sqrt();
    let points = new_points(&m, &out);
    assert!(points.iter().all(|p| p.z >= -1e-9));
    let top = points.iter().map(|p| p.z).fold(0.0, f64::max);
    assert!(top > 0.3 && top <= radius + 1e-9, "dome height {top}");
}

#[test]
fn the_outline_of_a_flat_sheet_closes_with_a_pillow_behind_it() {
    // a flat grid facing +z: its only loop is its outline, and a patch can only lie behind it
    let m = grid_with_hole(6, |_, _| false);
    let (out, report) = fill_holes(&m, &FillOptions::default()).unwrap();
    assert_eq!(report.filled(), 1, "{:?}", report.holes);
    let note = report.holes[0].shape_note.as_deref().unwrap_or("");
    assert!(note.contains("inflated outward") && note.contains("membrane"), "{note}");
    assert_closed_clean(&m, &out, 2, "pillow");
    let points = new_points(&m, &out);
    assert!(points.iter().all(|p| p.z <= 1e-9), "the pillow lies behind the sheet");
    assert!(points.iter().any(|p| p.z < -0.1));
    // keep_borders leaves the outline open
    let options = FillOptions {
        keep_borders: true,
        ..FillOptions::default()
    };
    let (kept, report) = fill_holes(&m, &options).unwrap();
    assert_eq!((report.excluded(), kept), (1, m));
}

#[test]
fn the_outline_of_a_wavy_sheet_closes_with_a_refined_faired_pillow_behind_it() {
    // no face beside the outline lies in one plane, but all face away from the patch: the
    // inflated patches come first, and the outline closes refined and faired
    let m = wavy_sheet(50);
    let (out, report) = fill_holes(&m, &FillOptions::default()).unwrap();
    let h = &report.holes[0];
    assert_eq!((report.holes.len(), report.filled()), (1, 1), "{:?}", h.tried);
    assert_eq!(h.boundary_edges, 200);
    let note = h.shape_note.as_deref().unwrap_or("");
    assert!(note.contains("inflated outward") && note.contains("bounds a sheet"), "{note}");
    assert!(h.refined && h.fairing != holefill::Fairing::None, "{h:?}");
    assert!(h.tried.iter().all(|a| a.inflated), "{:?}", h.tried);
    assert_closed_clean(&m, &out, 2, "wavy pillow");
    // behind the sheet: below it wherever it is, and about as dense as the sheet
    let points = new_points(&m, &out);
    assert!(points.iter().all(|p| p.z <= wave(p.x, p.y) + 1e-9), "the pillow lies behind the sheet");
    assert!(points.iter().any(|p| p.z < wave(p.x, p.y) - 0.02));
    let added = out.triangles.len() - m.triangles.len();
    assert!(added > m.triangles.len() / 2 && added < 2 * m.triangles.len(), "{added} new faces");
}

/// A unit sphere of `segments` longitudes and `rows` latitude rings, open below z = −0.6:
/// one round loop of `segments` edges.
fn sphere_open_below(segments: usize, rows: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let cut = (-0.6f64).acos();
    let mut positions = vec![[0.0, 0.0, 1.0]];
    for k in 1..=rows {
        let t = cut * k as f64 / rows as f64;
        for s in 0..segments {
            let f = std::f64::consts::TAU * s as f64 / segments as f64;
            positions.push([t.sin() * f.cos(), t.sin() * f.sin(), t.cos()]);
        }
    }
    let ring = |k: usize, s: usize| (1 + (k - 1) * segments + s % segments) as u32;
    let mut triangles: Vec<[u32; 3]> = (0..segments).map(|s| [0, ring(1, s), ring(1, s + 1)]).collect();
    for k in 1..rows {
        for s in 0..segments {
            let (a, b, c, d) = (ring(k, s), ring(k, s + 1), ring(k + 1, s + 1), ring(k + 1, s));
            triangles.push([b, a, d]);
            triangles.push([b, d, c]);
        }
    }
    (positions, triangles)
}

/// Appends a closed ellipsoid (centre `c`, semi-axes `r`, `n` latitude steps).
fn add_ellipsoid(positions: &mut Vec<[f64; 3]>, triangles: &mut Vec<[u32; 3]>, c: [f64; 3], r: [f64; 3], n: usize) {
    let base = positions.len() as u32;
    let m = 2 * n;
    positions.push([c[0], c[1], c[2] + r[2]]);
    for k in 1..n {
        let t = std::f64::consts::PI * k as f64 / n as f64;
        for s in 0..m {
            let f = std::f64::consts::TAU * s as f64 / m as f64;
            positions.push([c[0] + r[0] * t.sin() * f.cos(), c[1] + r[1] * t.sin() * f.sin(), c[2] + r[2] * t.cos()]);
        }
    }
    positions.push([c[0], c[1], c[2] - r[2]]);
    let ring = |k: usize, s: usize| base + (1 + (k - 1) * m + s % m) as u32;
    let bottom = base + 1 + ((n - 1) * m) as u32;
    for s in 0..m {
        triangles.push([base, ring(1, s), ring(1, s + 1)]);
        triangles.push([bottom, ring(n - 1, s + 1), ring(n - 1, s)]);
    }
    for k in 1..n - 1 {
        for s in 0..m {
            let (a, b, cc, d) = (ring(k, s), ring(k, s + 1), ring(k + 1, s + 1), ring(k + 1, s));
            triangles.push([b, a, d]);
            triangles.push([b, d, cc]);
        }
    }
}

#[test]
fn a_hole_whose_opening_holds_other_parts_is_given_up_after_one_attempt_of_each_kind() {
    // a body open below with tall closed posts standing in its opening (as a car's wheels
    // and axles in its underside): every plain patch crosses a post, and so does every
    // inflated one, up to the loop's radius either way
    let (mut positions, mut triangles) = sphere_open_below(96, 10);
    let body = mesh(positions.clone(), triangles.clone());
    for k in 0..8 {
        let a = std::f64::consts::TAU * k as f64 / 8.0;
        let c = [0.62 * a.cos(), 0.62 * a.sin(), -0.6];
        add_ellipsoid(&mut positions, &mut triangles, c, [0.12, 0.12, 0.72], 6);
    }
    add_ellipsoid(&mut positions, &mut triangles, [0.0, 0.0, -0.6], [0.12, 0.12, 1.5], 6);
    let m = mesh(positions, triangles);
    assert!(self_intersections(&m).is_empty());
    let (out, report) = fill_holes(&m, &FillOptions::default()).unwrap();
    assert_eq!(report.holes.len(), 1);
    let h = &report.holes[0];
    match &h.status {
        HoleStatus::LeftOpen { reason } => {
            assert!(reason.starts_with(holefill::fill::CROSSES_OTHER_PART), "{reason}")
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(out, m, "nothing added, nothing lost");
    // the crossing is the patch's shape, not its triangulation: no other method is tried
    let kinds: Vec<bool> = h.tried.iter().map(|a| a.inflated).collect();
    assert_eq!(kinds, [false, true], "{:?}", h.tried);
    // without the posts the same loop fills at once
    let (closed, report) = fill_holes(&body, &FillOptions::default()).unwrap();
    assert_eq!(report.filled(), 1);
    assert_eq!(report.holes[0].tried.len(), 1, "{:?}", report.holes[0].tried);
    assert_closed_clean(&body, &closed, 2, "body without posts");
}
