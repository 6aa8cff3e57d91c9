//! Loops that pass through the mesh (`fill_pierced_loops`): on a crafted needle and on the
//! real open models, checked against an independent brute-force test of the loop's edges.

use crate::common::shared_model;
use crate::grid_with_hole;
use glam::DVec3;
use holefill::fill::{fill_holes, FillOptions};
use holefill::{
    clean, detect_holes, self_intersections, CleanOptions, FillMethod, HalfEdgeMesh, HoleStatus, Mesh,
    NonManifoldPolicy,
};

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
