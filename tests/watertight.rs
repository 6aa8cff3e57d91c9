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


/// Directed edges of `m`'s faces (corners that repeat skipped), with how many faces run each.
fn directed_edges(m: &Mesh) -> std::collections::HashMap<(u32, u32), usize> {
    let mut edges = std::collections::HashMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a != b {
                *edges.entry((a, b)).or_insert(0) += 1;
            }
        }
    }
    edges
}

/// Faces on the undirected edge `{a, b}` of `edges`.
fn faces_on(edges: &std::collections::HashMap<(u32, u32), usize>, a: u32, b: u32) -> usize {
    edges.get(&(a, b)).copied().unwrap_or(0) + edges.get(&(b, a)).copied().unwrap_or(0)
}

/// The soak's invariants of a fill (issue #18's soak found them broken on loops through
/// split pinch vertices): the fill adds no face to an edge that had two already, runs no
/// edge a second time the same way, and every loop edge it reports is a boundary
/// half-edge of the input.
fn assert_fill_keeps_edges_manifold(m: &Mesh, what: &str) {
    let before = directed_edges(m);
    let he = HalfEdgeMesh::build(m, NonManifoldPolicy::Split).unwrap();
    for hole in detect_holes(&he) {
        let n = hole.vertices.len();
        for i in 0..n {
            let (a, b) = (hole.vertices[i], hole.vertices[(i + 1) % n]);
            assert!(
                before.contains_key(&(b, a)),
                "{what}: loop {:?} runs {a} → {b}, which no face borders",
                hole.vertices
            );
        }
    }
    let options = FillOptions { keep_borders: false, fill_pierced_loops: false, ..FillOptions::default() };
    let (out, report) = fill_holes(m, &options).unwrap();
    let after = directed_edges(&out);
    for (&(a, b), &count) in &after {
        let was = faces_on(&before, a, b);
        let now = faces_on(&after, a, b);
        assert!(now <= 2 || now == was, "{what}: edge {a}-{b} has {now} faces (had {was}); {:?}", report.holes);
        assert!(count == 1 || count == before.get(&(a, b)).copied().unwrap_or(0),
            "{what}: edge {a} → {b} is run by {count} faces; {:?}", report.holes);
    }
}

/// Two triangles that touch at one vertex and overlap round it in projection (the fans of
/// a pinch vertex that do not lie side by side): pairing the boundary edges at the pinch
/// by angle would send both incoming edges to one outgoing edge and trace loops along
/// edges the mesh does not have; the loops stay the fans' own.
#[test]
fn loops_at_a_pinch_of_overlapping_fans_run_along_the_input_boundary() {
    let m = Mesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.5],
            [-1.0, 1.0, 0.5],
        ],
        vec![[0, 1, 2], [0, 3, 4]],
    )
    .unwrap();
    let he = HalfEdgeMesh::build(&m, NonManifoldPolicy::Split).unwrap();
    assert_eq!(he.report().nonmanifold_vertices, 1);
    let holes = detect_holes(&he);
    assert_eq!(holes.iter().map(|h| h.edge_count()).sum::<usize>(), 6, "{holes:?}");
    assert_fill_keeps_edges_manifold(&m, "two triangles at a pinch");
}

/// A square hole in a grid one of whose edges also carries a fin running it the grid's
/// way (the half-edge view leaves both faces unpaired): any patch of the hole, or of the
/// fin's own loop, would be a third face on that edge; both stay open and say why.
#[test]
fn a_loop_along_an_edge_with_two_faces_is_left_open() {
    let n = 3usize;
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
            if (i, j) != (1, 1) {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
    }
    // the hole's bottom edge is run (2,1) → (1,1) by the grid face below it, and by the fin
    positions.push([1.5, 1.5, 1.0]);
    let tip = positions.len() as u32 - 1;
    triangles.push([id(2, 1), id(1, 1), tip]);
    let m = Mesh::new(positions, triangles).unwrap();
    assert_fill_keeps_edges_manifold(&m, "grid with a fin on a hole's edge");
    // the fin's loop is its piece's outer border: not kept here
    let (_, report) = fill_holes(&m, &FillOptions::default()).unwrap();
    let along: Vec<_> = report
        .holes
        .iter()
        .filter(|h| matches!(&h.status, HoleStatus::LeftOpen { reason } if reason.starts_with(holefill::fill::LOOP_EDGE_NOT_BOUNDARY)))
        .collect();
    assert_eq!(along.len(), 2, "{:?}", report.holes);
}
