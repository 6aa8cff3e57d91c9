//! Water-tight by default (issue #12): a closed mesh whose only defects are stored-twice or
//! degenerate faces stays closed through cleaning and filling, and holes that lie close
//! together on a closed surface all close.

mod common;

use common::{icosphere, pseudo_random};
use holefill::{
    clean, detect_holes, fill_holes, self_intersections, CleanOptions, FillOptions, HalfEdgeMesh,
    HoleStatus, Mesh, NonManifoldPolicy,
};

/// The defects a closed mesh may carry that lose nothing when mended.
#[derive(Debug, Clone, Copy)]
enum Defect {
    /// Two neighbouring faces stored twice, as they are (their shared edge then has four
    /// faces, their other edges three).
    Duplicated,
    /// The same, the copies flipped.
    FlippedDuplicated,
    /// Two faces stored twice over their own copies of the vertices (same positions).
    DuplicatedOnCopiedVertices,
    /// Faces that repeat a vertex.
    Degenerate,
}

const DEFECTS: [Defect; 4] = [
    Defect::Duplicated,
    Defect::FlippedDuplicated,
    Defect::DuplicatedOnCopiedVertices,
    Defect::Degenerate,
];

/// Two faces of `m` that share an edge.
fn neighbouring_faces(m: &Mesh, seed: u64) -> (usize, usize) {
    let f = (seed % m.triangles.len() as u64) as usize;
    let t = m.triangles[f];
    let g = m
        .triangles
        .iter()
        .position(|u| (0..3).any(|k| u[k] == t[1] && u[(k + 1) % 3] == t[0]))
        .expect("a closed mesh has a neighbour across every edge");
    (f, g)
}

fn with_defects(m: &Mesh, defects: &[Defect], seed: u64) -> Mesh {
    let mut out = m.clone();
    let mut state = seed;
    for &d in defects {
        let (f, g) = neighbouring_faces(m, pseudo_random(&mut state));
        match d {
            Defect::Duplicated => out.triangles.extend([m.triangles[f], m.triangles[g]]),
            Defect::FlippedDuplicated => out.triangles.extend(
                [m.triangles[f], m.triangles[g]].map(|t| [t[0], t[2], t[1]]),
            ),
            Defect::DuplicatedOnCopiedVertices => {
                for t in [m.triangles[f], m.triangles[g]] {
                    let base = out.positions.len() as u32;
                    out.positions.extend(t.map(|v| m.positions[v as usize]));
                    out.triangles.push([base, base + 1, base + 2]);
                }
            }
            Defect::Degenerate => {
                let t = m.triangles[f];
                out.triangles.extend([[t[0], t[0], t[1]], [t[2], t[1], t[2]]]);
            }
        }
    }
    Mesh::new(out.positions, out.triangles).unwrap()
}

/// Closed (no boundary loop), manifold and consistently oriented, with `faces` faces.
fn assert_closed(m: &Mesh, faces: usize, what: &str) {
    let he = HalfEdgeMesh::build(m, NonManifoldPolicy::Reject)
        .unwrap_or_else(|e| panic!("{what}: not manifold or not oriented: {e}"));
    assert!(detect_holes(&he).is_empty(), "{what}: {} holes", detect_holes(&he).len());
    assert_eq!(m.triangles.len(), faces, "{what}: faces");
}

/// Issue #12, "never open a closed mesh": icospheres of 80 and 81,920 faces with each
/// defect kind (and all of them at once) stay closed through both cleanings and through
/// the fill (with the cleaning first, as the command line and Python run it); nothing but
/// the extra copies and degenerate faces is removed.
#[test]
fn a_closed_mesh_with_stored_twice_or_degenerate_faces_stays_closed() {
    for levels in [1, 6] {
        let sphere = icosphere(levels, 1.0);
        let faces = sphere.triangles.len();
        let cases: Vec<Vec<Defect>> =
            DEFECTS.iter().map(|&d| vec![d]).chain(std::iter::once(DEFECTS.to_vec())).collect();
        for (k, defects) in cases.iter().enumerate() {
            let m = with_defects(&sphere, defects, 11 + k as u64);
            let what = format!("{faces}-face sphere with {defects:?}");
            for (name, options) in [
                ("clean", CleanOptions::default()),
                ("non-destructive clean", CleanOptions::non_destructive()),
            ] {
                let (out, report) = clean(&m, &options).unwrap();
                assert_closed(&out, faces, &format!("{what}, {name}"));
                assert_eq!(report.faces_removed_for_illegal_edges, 0, "{what}, {name}");
            }
            let options = FillOptions { clean_first: true, ..FillOptions::default() };
            let (out, report) = fill_holes(&m, &options).unwrap();
            assert!(report.holes.is_empty(), "{what}: fill found holes: {:?}",
                report.holes.iter().map(|h| &h.status).collect::<Vec<_>>());
            assert_closed(&out, faces, &format!("{what}, fill"));
        }
    }
}

/// An icosphere (`levels` subdivisions) with `holes` small disc holes cut at random
/// centres: each removes the faces whose centroids lie within a random radius (0.4 to 2
/// mean edge lengths, so the smallest remove one or two faces) of a random point on the
/// sphere. Discs do not overlap, but they may touch or nearly touch: neighbouring holes
/// then share vertices or are a thin strip of faces apart.
fn sphere_with_disc_holes(levels: u32, holes: usize, seed: u64) -> Mesh {
    let sphere = icosphere(levels, 1.0);
    let edge = (4.0 * std::f64::consts::PI / (sphere.triangles.len() as f64 * 0.433)).sqrt();
    let mut state = seed;
    let mut unit = || (pseudo_random(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
    let mut centres: Vec<(glam::DVec3, f64)> = Vec::with_capacity(holes);
    while centres.len() < holes {
        let (z, phi) = (2.0 * unit() - 1.0, std::f64::consts::TAU * unit());
        let r = (1.0 - z * z).sqrt();
        let radius = edge * (0.4 + 1.6 * unit());
        let c = glam::DVec3::new(r * phi.cos(), r * phi.sin(), z);
        if centres.iter().all(|(d, s)| (c - *d).length() >= radius + s) {
            centres.push((c, radius));
        }
    }
    // a grid over the sphere's box, so each face looks only at the centres near it
    let cell = 4.0 * edge;
    let key = |p: glam::DVec3| (p / cell).floor().as_ivec3();
    let mut grid: std::collections::HashMap<glam::IVec3, Vec<usize>> = Default::default();
    for (i, (c, _)) in centres.iter().enumerate() {
        grid.entry(key(*c)).or_default().push(i);
    }
    let triangles = sphere
        .triangles
        .iter()
        .filter(|t| {
            let p = t.iter().map(|&v| glam::DVec3::from_array(sphere.positions[v as usize])).sum::<glam::DVec3>() / 3.0;
            let k = key(p);
            !(-1..=1).any(|x| (-1..=1).any(|y| (-1..=1).any(|z| {
                grid.get(&(k + glam::IVec3::new(x, y, z))).is_some_and(|cs| {
                    cs.iter().any(|&i| (p - centres[i].0).length() < centres[i].1)
                })
            })))
        })
        .copied()
        .collect();
    common::compact(&Mesh::new(sphere.positions, triangles).unwrap())
}

/// Issue #12, "holes close together": a closed sphere of 81,920 faces with 300 small disc
/// holes cut at random, some touching or nearly touching, closes completely with the
/// defaults: a hole whose patch loses a conflict with a neighbour's is refilled against
/// the stitched winner. The result is closed, manifold, oriented, free of
/// self-intersections and keeps every original face and vertex.
#[test]
fn many_small_holes_close_together_on_a_sphere() {
    let m = sphere_with_disc_holes(6, 300, 5);
    let he = HalfEdgeMesh::build(&m, NonManifoldPolicy::Split).unwrap();
    let holes = detect_holes(&he).len();
    assert!(holes > 150, "{holes} holes cut");
    let (out, report) = fill_holes(&m, &FillOptions { clean_first: true, ..FillOptions::default() }).unwrap();
    let open: Vec<(usize, &HoleStatus)> = report
        .holes
        .iter()
        .filter(|h| h.status != HoleStatus::Filled)
        .map(|h| (h.index, &h.status))
        .collect();
    eprintln!("{} faces, {holes} holes, {} filled in {:.2}s", m.triangles.len(), report.filled(), report.seconds);
    assert!(open.is_empty(), "{} left open: {:?}", open.len(), &open[..open.len().min(5)]);
    assert_closed(&out, out.triangles.len(), "filled sphere");
    assert_eq!(&out.triangles[..m.triangles.len()], &m.triangles[..], "original faces kept");
    assert_eq!(&out.positions[..m.positions.len()], &m.positions[..], "original vertices kept");
    let si = self_intersections(&out);
    assert!(si.is_empty(), "{} self-intersecting pairs, e.g. {:?}", si.len(), &si[..si.len().min(3)]);
}

