//! The fill engine: disc-shaped holes cut from the closed shared models, the real open
//! models, and rule tests of each method on crafted loops.

mod common;

use common::wavy::{wave, wavy_sheet};
use common::{cut_disc, euler_characteristic, manifold_version, pseudo_random, shared_model};
use glam::DVec3;
use holefill::fill::{cdt, fill_holes, min_weight, split, FillOptions};
use holefill::{
    clean, detect_holes, self_intersections, CleanOptions, FillMethod, HalfEdgeMesh, HoleStatus,
    Mesh, NonManifoldPolicy, Patch,
};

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

fn mesh(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Mesh {
    Mesh::new(positions, triangles).unwrap()
}

/// Closed, manifold, consistently oriented (the builder refuses inconsistent edges),
/// structurally sound, without self-intersections, with the given Euler characteristic,
/// and starting with the input's triangles.
fn assert_closed_clean(input: &Mesh, output: &Mesh, euler: i64, what: &str) {
    let he = HalfEdgeMesh::build(output, NonManifoldPolicy::Reject)
        .unwrap_or_else(|e| panic!("{what}: output not manifold/oriented: {e}"));
    he.check_invariants()
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        he.boundary_loops().is_empty(),
        "{what}: output has {} boundary loops",
        he.boundary_loops().len()
    );
    assert_eq!(
        euler_characteristic(output),
        euler,
        "{what}: Euler characteristic not restored"
    );
    assert_eq!(
        &output.triangles[..input.triangles.len()],
        &input.triangles[..],
        "{what}: original triangles changed"
    );
    assert_eq!(
        &output.positions[..input.positions.len()],
        &input.positions[..],
        "{what}: original vertices changed"
    );
    // pairs among the input's own faces are the input's business (cow.obj has some)
    let new_faces = input.triangles.len() as u32;
    let si: Vec<(u32, u32)> = self_intersections(output)
        .into_iter()
        .filter(|&(_, g)| g >= new_faces)
        .collect();
    assert!(
        si.is_empty(),
        "{what}: {} new self-intersecting face pairs, e.g. {:?}",
        si.len(),
        &si[..si.len().min(3)]
    );
}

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

/// Whether the segment `p`–`q` passes through the inside of triangle `t` (a plain
/// floating-point Möller–Trumbore test with a margin, independent of the engine's exact
/// predicates): the claim behind [`holefill::fill::LOOP_PASSES_THROUGH_MESH`].
fn segment_pierces_triangle(p: DVec3, q: DVec3, t: [DVec3; 3]) -> bool {
    let (d, e1, e2) = (q - p, t[1] - t[0], t[2] - t[0]);
    let h = d.cross(e2);
    let a = e1.dot(h);
    if a.abs() < 1e-14 * d.length() * e1.length() * e2.length() {
        return false;
    }
    let s = p - t[0];
    let u = s.dot(h) / a;
    let r = s.cross(e1);
    let v = d.dot(r) / a;
    let w = e2.dot(r) / a;
    let margin = 1e-6;
    u > margin && v > margin && u + v < 1.0 - margin && w > margin && w < 1.0 - margin
}

/// Whether an edge of `loop_vertices` passes through a face of `mesh` that does not touch it.
fn loop_pierces(mesh: &Mesh, loop_vertices: &[u32]) -> bool {
    !faces_pierced_by_loop(mesh, loop_vertices).is_empty()
}

/// A real open model as the fill tests take it: cleaned without loss of data, beetle (with
/// its 47 non-manifold edges) by the full cleaning.
fn cleaned_open_model(name: &str) -> Option<Mesh> {
    let model = shared_model(name)?;
    let cleaning = if name == "beetle.obj" {
        CleanOptions::default()
    } else {
        CleanOptions::non_destructive()
    };
    Some(clean(&model, &cleaning).unwrap().0)
}

/// With `fill_pierced_loops` off, on the real open models (after the non-destructive
/// cleaning the Python face runs first; beetle's 47 non-manifold edges after the full
/// cleaning) the fill closes every hole except those whose own loop passes through a face
/// of the mesh (the teapot's handle end through its body, suzanne's eye rims through her
/// eyeballs, beetle's eye rims) — every patch contains that loop edge, so every patch would
/// intersect that face; such a hole is left open with that reason, which is checked here by
/// an independent test of the loop's edges. It creates no self-intersection and keeps every
/// original triangle.
#[test]
fn keeping_pierced_loops_open_closes_every_other_hole_without_new_intersections() {
    for name in [
        "stanford-bunny.obj",
        "woody.obj",
        "alligator.obj",
        "teapot.obj",
        "suzanne.obj",
        "beetle.obj",
    ] {
        let Some(model) = cleaned_open_model(name) else {
            return;
        };
        let options = FillOptions {
            fill_pierced_loops: false,
            ..FillOptions::default()
        };
        let (out, report) = fill_holes(&model, &options).unwrap();
        let mut open = 0;
        for h in &report.holes {
            let what = format!("{name} hole {} ({} edges)", h.index, h.boundary_edges);
            match &h.status {
                HoleStatus::Filled => {}
                HoleStatus::LeftOpen { reason } => {
                    open += 1;
                    assert!(
                        reason.starts_with(holefill::fill::LOOP_PASSES_THROUGH_MESH),
                        "{what} left open: {reason}"
                    );
                    let he = HalfEdgeMesh::build(&model, NonManifoldPolicy::Split).unwrap();
                    let hole = &detect_holes(&he)[h.index];
                    assert!(
                        loop_pierces(&model, &hole.vertices),
                        "{what}: left open as pierced, but no loop edge passes through a face"
                    );
                }
                HoleStatus::Excluded { reason } => panic!("{what} excluded: {reason}"),
            }
        }
        eprintln!(
            "{name}: {} holes, {} filled, {open} open (loop through the mesh), {} new faces, {:.3}s",
            report.holes.len(),
            report.filled(),
            out.triangles.len() - model.triangles.len(),
            report.seconds
        );
        assert_eq!(
            &out.triangles[..model.triangles.len()],
            &model.triangles[..],
            "{name}: original triangles kept"
        );
        assert_eq!(
            &out.positions[..model.positions.len()],
            &model.positions[..],
            "{name}: original vertices kept"
        );
        let new_faces = model.triangles.len() as u32;
        let created: Vec<(u32, u32)> = self_intersections(&out)
            .into_iter()
            .filter(|&(_, g)| g >= new_faces)
            .collect();
        assert!(
            created.is_empty(),
            "{name}: {} new self-intersecting pairs, e.g. {:?}",
            created.len(),
            &created[..created.len().min(3)]
        );
        let he = HalfEdgeMesh::build(&out, NonManifoldPolicy::Split).unwrap();
        assert_eq!(detect_holes(&he).len(), open, "{name}: no other boundary left");
    }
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

/// A planar grid of `n × n` unit squares (z = 0) without the cells for which `hole` is
/// true; triangles face +z.
fn grid_with_hole(n: usize, hole: impl Fn(usize, usize) -> bool) -> Mesh {
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let positions = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| [i as f64, j as f64, 0.0]))
        .collect();
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            if !hole(i, j) {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
    }
    mesh(positions, triangles)
}

fn patch_points(he: &HalfEdgeMesh, patch: &Patch, t: &[u32; 3]) -> [DVec3; 3] {
    let nb = patch.boundary.len();
    t.map(|v| {
        if (v as usize) < nb {
            he.position(patch.boundary[v as usize])
        } else {
            DVec3::from_array(patch.interior[v as usize - nb])
        }
    })
}

#[test]
fn cdt_of_an_l_shaped_loop_covers_exactly_the_l() {
    // cells [2,6)×[2,4) and [2,4)×[4,6): an L of area 12 with collinear loop vertices
    let inside = |x: f64, y: f64| {
        (2.0..6.0).contains(&x) && (2.0..4.0).contains(&y)
            || (2.0..4.0).contains(&x) && (4.0..6.0).contains(&y)
    };
    let m = grid_with_hole(8, |i, j| inside(i as f64 + 0.5, j as f64 + 0.5));
    let he = HalfEdgeMesh::build(&m, NonManifoldPolicy::Split).unwrap();
    let holes = detect_holes(&he);
    let hole = holes
        .iter()
        .find(|h| !h.is_outer_border)
        .expect("the L hole");
    assert_eq!(hole.edge_count(), 16);
    let patch = cdt(&he, hole).unwrap();
    let mut area = 0.0;
    for t in &patch.triangles {
        let [a, b, c] = patch_points(&he, &patch, t);
        let n = (b - a).cross(c - a);
        assert!(n.z > 0.0, "triangle faces +z like the grid");
        area += 0.5 * n.length();
        let g = (a + b + c) / 3.0;
        assert!(inside(g.x, g.y), "triangle centroid {g} inside the L");
        assert!(
            [a, b, c].iter().all(|p| p.z.abs() < 1e-12),
            "planar hole stays planar"
        );
    }
    assert!((area - 12.0).abs() < 1e-9, "area {area}");
    // through the engine, leaving the grid's outer border open
    let (out, report) = fill_holes(
        &m,
        &FillOptions {
            method: FillMethod::Cdt,
            keep_borders: true,
            ..FillOptions::default()
        },
    )
    .unwrap();
    assert_eq!(report.filled(), 1);
    assert_eq!(report.excluded(), 1);
    assert!(self_intersections(&out).is_empty());
}

/// A band of quads between two loops given by the same parameterisation (`inner(s)` and
/// `outer(s)` for `s` in `0..n`), oriented so that the hole inside `inner` winds with
/// `inner`'s order.
fn band(n: usize, inner: impl Fn(usize) -> DVec3, outer: impl Fn(usize) -> DVec3) -> Mesh {
    let mut positions = Vec::with_capacity(2 * n);
    for s in 0..n {
        positions.push(inner(s).to_array());
    }
    for s in 0..n {
        positions.push(outer(s).to_array());
    }
    let mut triangles = Vec::new();
    for s in 0..n {
        let t = (s + 1) % n;
        let (a, b, c, d) = (s as u32, t as u32, (n + t) as u32, (n + s) as u32);
        // inner edge b -> a in the faces, so the hole loop runs a -> b
        triangles.push([b, a, d]);
        triangles.push([b, d, c]);
    }
    mesh(positions, triangles)
}

/// Whether every vertex of the triangle lies within `tol` of one common plane among
/// `planes` (point, normal).
fn on_one_plane(p: &[DVec3; 3], planes: &[(DVec3, DVec3)], tol: f64) -> bool {
    planes
        .iter()
        .any(|(o, n)| p.iter().all(|q| (*q - *o).dot(*n).abs() < tol))
}

#[test]
fn split_cuts_a_saddle_into_planar_parts() {
    // z = x y over the square [-1, 1]²: every side is a straight line, consecutive sides
    // span a plane, the loop as a whole is not planar
    let k = 8;
    let square = |s: usize, r: f64| -> DVec3 {
        let side = s / k;
        let f = (s % k) as f64 / k as f64 * 2.0 - 1.0;
        let (x, y) = match side {
            0 => (f, -1.0),
            1 => (1.0, f),
            2 => (-f, 1.0),
            _ => (-1.0, -f),
        };
        let (x, y) = (r * x, r * y);
        DVec3::new(x, y, x * y)
    };
    let m = band(4 * k, |s| square(s, 1.0), |s| square(s, 1.5));
    let he = HalfEdgeMesh::build(&m, NonManifoldPolicy::Split).unwrap();
    let holes = detect_holes(&he);
    let hole = holes
        .iter()
        .find(|h| h.edge_count() == 4 * k && !h.is_outer_border)
        .expect("inner loop");
    assert!(hole.planarity > 0.05, "the saddle loop is not planar");
    let patch = split(&he, hole).unwrap();
    let corners = [
        DVec3::new(-1.0, -1.0, 1.0),
        DVec3::new(1.0, -1.0, -1.0),
        DVec3::new(1.0, 1.0, 1.0),
        DVec3::new(-1.0, 1.0, -1.0),
    ];
    let planes: Vec<(DVec3, DVec3)> = (0..4)
        .map(|c| {
            let (a, b, d) = (corners[c], corners[(c + 1) % 4], corners[(c + 3) % 4]);
            (a, (b - a).cross(d - a).normalize())
        })
        .collect();
    let mut used = [false; 4];
    for t in &patch.triangles {
        let p = patch_points(&he, &patch, t);
        assert!(
            on_one_plane(&p, &planes, 1e-9),
            "triangle {p:?} lies in a corner plane"
        );
        for (c, (o, n)) in planes.iter().enumerate() {
            if p.iter().all(|q| (*q - *o).dot(*n).abs() < 1e-9) {
                used[c] = true;
            }
        }
    }
    assert!(
        used.iter().filter(|&&u| u).count() >= 2,
        "at least two planar parts"
    );
    let (out, report) = fill_holes(
        &m,
        &FillOptions {
            method: FillMethod::Split,
            keep_borders: true,
            ..FillOptions::default()
        },
    )
    .unwrap();
    assert_eq!(report.filled(), 1, "{:?}", report.holes);
    assert!(self_intersections(&out).is_empty());
}

#[test]
fn split_handles_a_long_loop_over_three_planes() {
    // the L∞ ring around a cube corner: a skew hexagon whose sides lie pairwise on the
    // faces x = 1, y = 1, z = 1; 200 vertices per side, 1,200 in all
    let per_side = 200;
    let hexagon = |s: usize, t: f64| -> DVec3 {
        let side = s / per_side;
        let f = (s % per_side) as f64 / per_side as f64;
        let (lo, up) = (1.0 - t, 1.0 - t + f * t);
        let down = 1.0 - f * t;
        match side {
            0 => DVec3::new(1.0, lo, down),
            1 => DVec3::new(1.0, up, lo),
            2 => DVec3::new(down, 1.0, lo),
            3 => DVec3::new(lo, 1.0, up),
            4 => DVec3::new(lo, down, 1.0),
            _ => DVec3::new(up, lo, 1.0),
        }
    };
    let n = 6 * per_side;
    let m = band(n, |s| hexagon(s, 0.5), |s| hexagon(s, 0.6));
    let he = HalfEdgeMesh::build(&m, NonManifoldPolicy::Split).unwrap();
    let holes = detect_holes(&he);
    let hole = holes
        .iter()
        .find(|h| !h.is_outer_border)
        .expect("inner loop");
    assert_eq!(hole.edge_count(), n);
    let patch = split(&he, hole).unwrap();
    let planes = [
        (DVec3::ONE, DVec3::X),
        (DVec3::ONE, DVec3::Y),
        (DVec3::ONE, DVec3::Z),
    ];
    let on_faces = patch
        .triangles
        .iter()
        .filter(|t| on_one_plane(&patch_points(&he, &patch, t), &planes, 1e-9))
        .count();
    assert!(
        on_faces * 2 > patch.triangles.len(),
        "most triangles lie on the cube's faces"
    );
    let (out, report) = fill_holes(
        &m,
        &FillOptions {
            method: FillMethod::Split,
            keep_borders: true,
            ..FillOptions::default()
        },
    )
    .unwrap();
    assert_eq!(report.filled(), 1, "{:?}", report.holes[0].status);
    assert!(self_intersections(&out).is_empty());
}

#[test]
fn min_weight_of_a_convex_polygon_has_n_minus_2_triangles() {
    for n in [5usize, 12, 40, 150] {
        let ring = |s: usize, r: f64| {
            let a = std::f64::consts::TAU * s as f64 / n as f64;
            DVec3::new(r * a.cos(), r * a.sin(), 0.0)
        };
        let m = band(n, |s| ring(s, 1.0), |s| ring(s, 1.3));
        let he = HalfEdgeMesh::build(&m, NonManifoldPolicy::Split).unwrap();
        let holes = detect_holes(&he);
        let hole = holes.iter().find(|h| !h.is_outer_border).unwrap();
        let patch = min_weight(&he, hole).unwrap();
        assert_eq!(patch.triangles.len(), n - 2, "n = {n}");
        assert!(patch.interior.is_empty());
        let area: f64 = patch
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = patch_points(&he, &patch, t);
                let nrm = (b - a).cross(c - a);
                assert!(nrm.z > 0.0, "oriented like the band");
                0.5 * nrm.length()
            })
            .sum();
        let polygon = 0.5 * n as f64 * (std::f64::consts::TAU / n as f64).sin();
        assert!(
            (area - polygon).abs() < 1e-9,
            "n = {n}: area {area} vs {polygon}"
        );
    }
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

/// A hole whose loop passes through the mesh is filled by default, its report saying what
/// it crosses, and left open with that reason when `fill_pierced_loops` is off.
#[test]
fn a_loop_that_passes_through_the_mesh_closes_by_default_or_stays_open_with_that_reason() {
    // a needle through the loop edge (2, 2)–(3, 2) of a square hole
    let mut m = grid_with_hole(6, |i, j| (2..4).contains(&i) && (2..4).contains(&j));
    let base = m.positions.len() as u32;
    m.positions
        .extend([[2.5, 1.5, -1.0], [2.5, 2.5, -1.0], [2.5, 2.0, 1.0]]);
    m.triangles.push([base, base + 1, base + 2]);
    let inner = detect_holes(&HalfEdgeMesh::build(&m, NonManifoldPolicy::Split).unwrap())
        .into_iter()
        .find(|h| h.edge_count() == 8)
        .unwrap();
    assert!(loop_pierces(&m, &inner.vertices));
    for method in [FillMethod::Auto, FillMethod::Cdt] {
        let options = FillOptions {
            method,
            keep_borders: true,
            fill_pierced_loops: false,
            ..FillOptions::default()
        };
        let (out, report) = fill_holes(&m, &options).unwrap();
        let h = report.holes.iter().find(|h| h.boundary_edges == 8).unwrap();
        match &h.status {
            HoleStatus::LeftOpen { reason } => assert!(
                reason.starts_with(holefill::fill::LOOP_PASSES_THROUGH_MESH),
                "{reason}"
            ),
            other => panic!("{}: {other:?}", method.name()),
        }
        assert_eq!(out, m);
        let options = FillOptions { fill_pierced_loops: true, ..options };
        let (_, report) = fill_holes(&m, &options).unwrap();
        let h = report.holes.iter().find(|h| h.boundary_edges == 8).unwrap();
        assert_eq!(h.status, HoleStatus::Filled, "{}", method.name());
        assert!(h.crossing.as_deref().is_some_and(|c| c.contains("other part")), "{:?}", h.crossing);
    }
}

/// `clean_first` gives what cleaning and then filling gives, on spheres with holes and each
/// defect the non-destructive cleaning mends (and none): flipped faces, a duplicate face in
/// either orientation, a detached two-sided face, an inward closed component, a degenerate
/// face, a vertex at another's position (used or not).
#[test]
fn clean_first_equals_cleaning_then_filling() {
    let base = common::icosphere(2, 1.0);
    let mut state = 7u64;
    for case in 0..64u64 {
        let mut m = base.clone();
        // a few holes, so there is something to fill
        let mut removed = vec![false; m.triangles.len()];
        for _ in 0..3 {
            removed[(pseudo_random(&mut state) % m.triangles.len() as u64) as usize] = true;
        }
        let mut k = 0;
        m.triangles.retain(|_| {
            k += 1;
            !removed[k - 1]
        });
        let n = m.triangles.len() as u64;
        let defects = case % 8;
        let pick = |state: &mut u64| (pseudo_random(state) % n) as usize;
        if defects & 1 != 0 {
            let f = pick(&mut state);
            m.triangles[f].swap(1, 2);
        }
        if defects & 2 != 0 {
            let f = pick(&mut state);
            let mut t = m.triangles[f];
            if case % 3 == 0 {
                t.swap(0, 2);
            }
            m.triangles.push(t);
        }
        if defects & 4 != 0 {
            let v = m.positions.len() as u32;
            match case % 5 {
                // a detached triangle, both sides
                0 => {
                    m.positions.extend([[3.0, 0.0, 0.0], [4.0, 0.0, 0.0], [3.0, 1.0, 0.0]]);
                    m.triangles.extend([[v, v + 1, v + 2], [v, v + 2, v + 1]]);
                }
                // an inward tetrahedron beside the sphere
                1 => {
                    m.positions.extend([[3.0, 0.0, 0.0], [4.0, 0.0, 0.0], [3.0, 1.0, 0.0], [3.0, 0.0, 1.0]]);
                    m.triangles.extend([[v, v + 1, v + 2], [v, v + 3, v + 1], [v + 1, v + 3, v + 2], [v, v + 2, v + 3]]);
                }
                // a degenerate face
                2 => m.triangles.push([0, 0, 1]),
                // an unused vertex on top of vertex 0
                3 => m.positions.push(m.positions[0]),
                // a used one: a face on a copy of vertex 0
                _ => {
                    m.positions.push(m.positions[0]);
                    let t = m.triangles[pick(&mut state)];
                    m.triangles.push([v, t[1], t[2]]);
                }
            }
        }
        let options = FillOptions { clean_first: true, ..FillOptions::default() };
        let (filled, report) = fill_holes(&m, &options).unwrap();
        let (cleaned, clean_report) = clean(&m, &CleanOptions::non_destructive()).unwrap();
        let (expected, _) = fill_holes(&cleaned, &FillOptions::default()).unwrap();
        assert_eq!(report.clean.as_ref(), Some(&clean_report), "case {case}");
        assert_eq!(filled, expected, "case {case}");
    }
}

/// The faces that the edges of a loop pass through (brute force over every face).
fn faces_pierced_by_loop(mesh: &Mesh, loop_vertices: &[u32]) -> Vec<u32> {
    let n = loop_vertices.len();
    let pos = |v: u32| DVec3::from_array(mesh.positions[v as usize]);
    let mut faces: Vec<u32> = (0..n)
        .flat_map(|i| {
            let (a, b) = (loop_vertices[i], loop_vertices[(i + 1) % n]);
            mesh.triangles.iter().enumerate().filter_map(move |(f, t)| {
                (!t.contains(&a) && !t.contains(&b) && segment_pierces_triangle(pos(a), pos(b), t.map(pos)))
                    .then_some(f as u32)
            })
        })
        .collect();
    faces.sort_unstable();
    faces.dedup();
    faces
}

/// Issue #12: by default (`fill_pierced_loops`) the real open models close every hole —
/// teapot 6/6, suzanne 5/5, bunny 5/5, woody and alligator 1/1 — and beetle (after the full
/// cleaning) all but the one whose every patch also hits faces its loop does not cross.
/// The patches intersect nothing but what the pierced loops already cross: the other parts
/// that a loop passes through and the faces of its own part that it passes through
/// (computed here by brute force), so no two faces that were apart now intersect. Every
/// hole filled with the option off is filled with it on.
#[test]
fn real_open_models_close_every_hole_crossing_only_what_their_loops_cross() {
    for (name, holes, at_most_open) in [
        ("stanford-bunny.obj", 5, 0),
        ("woody.obj", 1, 0),
        ("alligator.obj", 1, 0),
        ("teapot.obj", 6, 0),
        ("suzanne.obj", 5, 0),
        ("beetle.obj", 19, 1),
    ] {
        let Some(model) = cleaned_open_model(name) else {
            return;
        };
        let he = HalfEdgeMesh::build(&model, NonManifoldPolicy::Split).unwrap();
        let (he_component, _) = he.face_components();
        let mut component = vec![u32::MAX; model.triangles.len()];
        for (f, &c) in he_component.iter().enumerate() {
            component[he.input_face(f as u32) as usize] = c;
        }
        let detected = detect_holes(&he);
        let mut allowed: Vec<u32> = Vec::new();
        for hole in &detected {
            for f in faces_pierced_by_loop(&model, &hole.vertices) {
                let c = component[f as usize];
                if c as usize == hole.component {
                    allowed.push(f);
                } else {
                    allowed.extend((0..model.triangles.len() as u32).filter(|&g| component[g as usize] == c));
                }
            }
        }
        allowed.sort_unstable();
        allowed.dedup();
        let (out, report) = fill_holes(&model, &FillOptions::default()).unwrap();
        let kept_open = FillOptions { fill_pierced_loops: false, ..FillOptions::default() };
        let (_, default_report) = fill_holes(&model, &kept_open).unwrap();
        assert_eq!(report.holes.len(), holes, "{name}: holes found");
        assert!(report.left_open() <= at_most_open, "{name}: {} left open: {:?}", report.left_open(),
            report.holes.iter().filter(|h| h.status != HoleStatus::Filled).map(|h| &h.status).collect::<Vec<_>>());
        for (h, d) in report.holes.iter().zip(&default_report.holes) {
            if d.status == HoleStatus::Filled {
                assert_eq!(h.status, HoleStatus::Filled, "{name} hole {}: filled with the option off", h.index);
            }
            let pierced = matches!(&d.status,
                HoleStatus::LeftOpen { reason } if reason.starts_with(holefill::fill::LOOP_PASSES_THROUGH_MESH));
            assert_eq!(h.crossing.is_some(), pierced, "{name} hole {}: {:?}", h.index, h.crossing);
        }
        eprintln!("{name}: {} of {} holes filled", report.filled(), report.holes.len());
        assert_eq!(&out.triangles[..model.triangles.len()], &model.triangles[..], "{name}: original triangles kept");
        assert_eq!(&out.positions[..model.positions.len()], &model.positions[..], "{name}: original vertices kept");
        let new_faces = model.triangles.len() as u32;
        for (f, g) in self_intersections(&out).into_iter().filter(|&(_, g)| g >= new_faces) {
            assert!(
                f < new_faces && allowed.binary_search(&f).is_ok(),
                "{name}: new face {g} intersects face {f}, which no pierced loop crosses"
            );
        }
        let he = HalfEdgeMesh::build(&out, NonManifoldPolicy::Split).unwrap();
        assert_eq!(detect_holes(&he).len(), report.left_open(), "{name}: no other boundary left");
    }
}

/// Filling a mesh whose pinch vertices `clean` split (their copies share a position) does
/// not weld them back: the cleaning before the fill welds only seams, so the filled mesh is
/// manifold.
#[test]
fn filling_after_clean_keeps_split_pinch_vertices_apart() {
    // two open pyramids (square base missing) meeting at their apex
    let mut positions = vec![[0.0, 0.0, 0.0]];
    let mut triangles = Vec::new();
    for side in [1.0, -1.0] {
        let base = positions.len() as u32;
        for (x, y) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
            positions.push([x, y, side]);
        }
        for k in 0..4u32 {
            let (a, b) = (base + k, base + (k + 1) % 4);
            triangles.push(if side > 0.0 { [0, a, b] } else { [0, b, a] });
        }
    }
    let pinched = Mesh::new(positions, triangles).unwrap();
    let (cleaned, report) = clean(&pinched, &CleanOptions::default()).unwrap();
    assert_eq!(report.nonmanifold_vertices_split, 1);
    let options = FillOptions { clean_first: true, ..FillOptions::default() };
    let (filled, report) = fill_holes(&cleaned, &options).unwrap();
    assert_eq!(report.filled(), 2);
    assert_eq!(report.clean.as_ref().map(|c| c.vertices_welded), Some(0));
    let he = HalfEdgeMesh::build(&filled, NonManifoldPolicy::Reject);
    assert!(he.is_ok(), "the filled mesh has a pinch vertex: {:?}", he.err());
    assert!(detect_holes(&he.unwrap()).is_empty());
}
