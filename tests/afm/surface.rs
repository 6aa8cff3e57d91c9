//! Surface fills of crafted holes: planes, an annulus, caps cut from spheres, a 2,000-edge
//! circle, two holes meeting at a vertex; every fill closed, oriented, with edges near the
//! loop's length.

use crate::{common, stitch};
use glam::{DVec2, DVec3};
use holefill::fill::afm::*;
use holefill::{detect_holes, HalfEdgeMesh, Hole, Mesh, NonManifoldPolicy, Patch};

/// Removes vertices no face uses.
fn compact(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Mesh {
    let mut map = vec![u32::MAX; positions.len()];
    let mut out = Vec::new();
    let tris = triangles
        .iter()
        .map(|t| {
            t.map(|v| {
                if map[v as usize] == u32::MAX {
                    map[v as usize] = out.len() as u32;
                    out.push(positions[v as usize]);
                }
                map[v as usize]
            })
        })
        .collect();
    Mesh::new(out, tris).unwrap()
}

fn patch_area(patch: &Patch, mesh: &Mesh) -> f64 {
    patch
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| patch_point(patch, mesh, i));
            0.5 * (b - a).cross(c - a).length()
        })
        .sum()
}

fn patch_point(patch: &Patch, mesh: &Mesh, i: u32) -> DVec3 {
    let n = patch.boundary.len();
    if (i as usize) < n {
        DVec3::from_array(mesh.positions[patch.boundary[i as usize] as usize])
    } else {
        DVec3::from_array(patch.interior[i as usize - n])
    }
}

/// Lengths of the patch's edges that are not edges of the hole's loop, over `l`.
fn new_edge_ratios(patch: &Patch, mesh: &Mesh, l: f64) -> Vec<f64> {
    let n = patch.boundary.len() as u32;
    let mut edges = std::collections::BTreeSet::new();
    for t in &patch.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let on_loop = a < n && b < n && ((a + 1) % n == b || (b + 1) % n == a);
            if !on_loop {
                edges.insert((a.min(b), a.max(b)));
            }
        }
    }
    edges
        .iter()
        .map(|&(a, b)| (patch_point(patch, mesh, a) - patch_point(patch, mesh, b)).length() / l)
        .collect()
}

/// Fills `hole` and checks what must hold for every fill: the stitched mesh is manifold,
/// consistently oriented (both checked by the Reject builder), passes the half-edge
/// invariants, has one boundary loop fewer, and the patch faces the hole's normal.
fn fill_and_check(mesh: &Mesh, hole: &Hole, he: &HalfEdgeMesh, eafm: bool) -> (Patch, Mesh) {
    let patch =
        advancing_front(he, hole, eafm).unwrap_or_else(|d| panic!("declined: {}", d.reason));
    assert_eq!(patch.boundary, hole.vertices);
    let loops_before = he.boundary_loops().len();
    let filled = stitch(mesh, &patch);
    let after = HalfEdgeMesh::build(&filled, NonManifoldPolicy::Reject)
        .expect("filled mesh is manifold and oriented");
    after.check_invariants().expect("half-edge invariants");
    assert_eq!(
        after.boundary_loops().len(),
        loops_before - 1,
        "the hole is closed"
    );
    let mut vector_area = DVec3::ZERO;
    for t in &patch.triangles {
        let [a, b, c] = t.map(|i| patch_point(&patch, mesh, i));
        vector_area += 0.5 * (b - a).cross(c - a);
    }
    assert!(
        vector_area.dot(DVec3::from_array(hole.normal)) > 0.0,
        "patch faces the hole's normal"
    );
    (patch, filled)
}

/// A `n × n` grid of unit squares in the plane z = 0, minus the faces `remove` rejects
/// (by face centroid), then moved by `transform`.
fn grid_with_hole(
    n: u32,
    remove: impl Fn(DVec2) -> bool,
    transform: impl Fn(DVec3) -> DVec3,
) -> Mesh {
    let mut positions = Vec::new();
    for y in 0..=n {
        for x in 0..=n {
            positions.push(transform(DVec3::new(x as f64, y as f64, 0.0)).to_array());
        }
    }
    let mut triangles = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let v = (n + 1) * y + x;
            let quad = [[v, v + 1, v + n + 2], [v, v + n + 2, v + n + 1]];
            let centroids = [
                DVec2::new(x as f64 + 2.0 / 3.0, y as f64 + 1.0 / 3.0),
                DVec2::new(x as f64 + 1.0 / 3.0, y as f64 + 2.0 / 3.0),
            ];
            for (t, c) in quad.iter().zip(centroids) {
                if !remove(c) {
                    triangles.push(*t);
                }
            }
        }
    }
    compact(&positions, &triangles)
}

/// An annulus between circles of radius `r` and `r + width`, `m` points on each: its
/// inner loop is a circular hole of `m` edges.
fn annulus(m: usize, r: f64, width: f64) -> Mesh {
    let mut positions = Vec::new();
    for ring in 0..2 {
        let rr = r + width * ring as f64;
        for i in 0..m {
            let a = std::f64::consts::TAU * (i as f64 + 0.5 * ring as f64) / m as f64;
            positions.push([rr * a.cos(), rr * a.sin(), 0.0]);
        }
    }
    let m32 = m as u32;
    let mut triangles = Vec::new();
    for i in 0..m32 {
        let j = (i + 1) % m32;
        triangles.push([i, j, m32 + i]);
        triangles.push([j, m32 + j, m32 + i]);
    }
    Mesh::new(positions, triangles).unwrap()
}

/// `mesh` without the faces whose centroid direction is within `angle` of `axis`.
fn cut_cap(mesh: &Mesh, axis: DVec3, angle: f64) -> Mesh {
    let keep: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .filter(|t| {
            let c = t
                .iter()
                .map(|&v| DVec3::from_array(mesh.positions[v as usize]))
                .sum::<DVec3>();
            c.normalize().dot(axis.normalize()) < angle.cos()
        })
        .copied()
        .collect();
    compact(&mesh.positions, &keep)
}

/// The only hole of `mesh`, or the one that is not its outer border.
fn inner_hole(he: &HalfEdgeMesh) -> Hole {
    let holes = detect_holes(he);
    holes
        .iter()
        .find(|h| !h.is_outer_border)
        .or(holes.first())
        .cloned()
        .expect("a hole")
}

fn report(
    name: &str,
    hole: &Hole,
    patch: &Patch,
    mesh: &Mesh,
    expected_area: f64,
) -> (f64, Vec<f64>) {
    let area = patch_area(patch, mesh);
    let ratios = new_edge_ratios(patch, mesh, hole.ring_mean_edge_length);
    let lo = ratios.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = ratios.iter().cloned().fold(0.0, f64::max);
    let within = ratios.iter().filter(|&&r| (0.5..=2.0).contains(&r)).count() as f64
        / ratios.len().max(1) as f64;
    eprintln!(
        "{name}: {} loop edges, {} new points, {} triangles, area {area:.4} (expected {expected_area:.4}), \
         new edges/L in [{lo:.2}, {hi:.2}], {:.1} % within 0.5–2",
        hole.edge_count(), patch.interior.len(), patch.triangles.len(), 100.0 * within
    );
    (area, ratios)
}

fn assert_edge_lengths(ratios: &[f64]) {
    assert!(
        ratios.iter().all(|&r| (0.2..=3.0).contains(&r)),
        "every new edge within 0.2–3 L"
    );
    let within = ratios.iter().filter(|&&r| (0.5..=2.0).contains(&r)).count();
    assert!(
        within as f64 >= 0.95 * ratios.len() as f64,
        "95 % of new edges within 0.5–2 L"
    );
}

#[test]
fn square_hole_in_a_tilted_plane() {
    let axis = DVec3::new(1.0, 2.0, 0.5).normalize();
    let rot = glam::DQuat::from_axis_angle(axis, 0.7);
    let mesh = grid_with_hole(
        12,
        |c| (3.0..9.0).contains(&c.x) && (3.0..9.0).contains(&c.y),
        |p| rot * p + DVec3::new(5.0, -2.0, 1.0),
    );
    let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Reject).unwrap();
    let hole = inner_hole(&he);
    assert_eq!(hole.edge_count(), 24);
    for eafm in [false, true] {
        let (patch, _) = fill_and_check(&mesh, &hole, &he, eafm);
        let (area, ratios) = report(
            if eafm { "square eafm" } else { "square afm" },
            &hole,
            &patch,
            &mesh,
            36.0,
        );
        assert!(
            (area - 36.0).abs() < 1e-9 * 36.0,
            "a planar patch covers the square exactly"
        );
        assert_edge_lengths(&ratios);
    }
}

#[test]
fn round_hole_in_a_plane() {
    let mesh = grid_with_hole(20, |c| (c - DVec2::splat(10.0)).length() < 6.0, |p| p);
    let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Reject).unwrap();
    let hole = inner_hole(&he);
    for eafm in [false, true] {
        let (patch, _) = fill_and_check(&mesh, &hole, &he, eafm);
        let (area, ratios) = report(
            if eafm { "disc eafm" } else { "disc afm" },
            &hole,
            &patch,
            &mesh,
            hole.projected_area,
        );
        assert!((area - hole.projected_area).abs() < 1e-9 * area);
        assert_edge_lengths(&ratios);
    }
}

#[test]
fn circular_loop_in_an_annulus() {
    let mesh = annulus(64, 5.0, 0.5);
    let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Reject).unwrap();
    let hole = inner_hole(&he);
    assert_eq!(hole.edge_count(), 64);
    for eafm in [false, true] {
        let (patch, _) = fill_and_check(&mesh, &hole, &he, eafm);
        let (area, ratios) = report(
            if eafm { "circle eafm" } else { "circle afm" },
            &hole,
            &patch,
            &mesh,
            hole.projected_area,
        );
        assert!((area - hole.projected_area).abs() < 1e-9 * area);
        assert_edge_lengths(&ratios);
    }
}

#[test]
fn cap_cut_from_a_sphere() {
    let r = 2.0;
    for (angle_deg, levels) in [(40.0f64, 3), (70.0, 3), (90.0, 4)] {
        let angle = angle_deg.to_radians();
        let sphere = common::icosphere(levels, r);
        let mesh = cut_cap(&sphere, DVec3::new(0.3, 0.2, 1.0), angle);
        let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Reject).unwrap();
        let hole = inner_hole(&he);
        for eafm in [false, true] {
            let (patch, filled) = fill_and_check(&mesh, &hole, &he, eafm);
            let after = HalfEdgeMesh::build(&filled, NonManifoldPolicy::Reject).unwrap();
            assert!(
                after.boundary_loops().is_empty(),
                "the sphere is closed again"
            );
            let (v, f) = (filled.positions.len() as i64, filled.triangles.len() as i64);
            assert_eq!(v - 3 * f / 2 + f, 2, "Euler characteristic of a sphere");
            let disc = hole.projected_area;
            let cap = 2.0 * std::f64::consts::PI * r * r * (1.0 - angle.cos());
            let name = format!(
                "sphere cap {angle_deg}° {}",
                if eafm { "eafm" } else { "afm" }
            );
            let (area, ratios) = report(&name, &hole, &patch, &mesh, cap);
            assert!(
                area > 0.95 * disc && area < 1.3 * cap,
                "patch area {area} between the disc {disc} and the cap {cap}"
            );
            assert_edge_lengths(&ratios);
            let intersections = holefill::self_intersections(&filled).len();
            assert_eq!(
                intersections, 0,
                "the filled sphere does not intersect itself"
            );
        }
    }
}

#[test]
fn two_thousand_edge_circle_fills_without_hanging() {
    let m = 2000;
    let r = m as f64 / std::f64::consts::TAU; // unit boundary edges
    let mesh = annulus(m, r, 1.0);
    let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Reject).unwrap();
    let hole = inner_hole(&he);
    assert_eq!(hole.edge_count(), m);
    let start = std::time::Instant::now();
    let filled = advancing_front(&he, &hole, true).map(|p| p.triangles.len());
    eprintln!(
        "2000-edge circle: {filled:?} triangles in {:.2} s",
        start.elapsed().as_secs_f64()
    );
    let (patch, _) = fill_and_check(&mesh, &hole, &he, true);
    let (area, ratios) = report(
        "2000-edge circle eafm",
        &hole,
        &patch,
        &mesh,
        hole.projected_area,
    );
    assert!((area - hole.projected_area).abs() < 1e-9 * area);
    assert_edge_lengths(&ratios);
}

#[test]
fn two_holes_meeting_at_a_vertex() {
    // two unit squares removed diagonally: their loops meet at the vertex (2, 2)
    let mesh = grid_with_hole(
        5,
        |c| (c.x.floor(), c.y.floor()) == (1.0, 1.0) || (c.x.floor(), c.y.floor()) == (2.0, 2.0),
        |p| p,
    );
    let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap();
    let holes: Vec<Hole> = detect_holes(&he)
        .into_iter()
        .filter(|h| !h.is_outer_border)
        .collect();
    for eafm in [false, true] {
        let mut filled = mesh.clone();
        for hole in &holes {
            let patch = advancing_front(&he, hole, eafm).unwrap_or_else(|d| panic!("{}", d.reason));
            filled = stitch(&filled, &patch);
        }
        let after = HalfEdgeMesh::build(&filled, NonManifoldPolicy::Reject)
            .expect("manifold after filling");
        after.check_invariants().unwrap();
        assert_eq!(
            after.boundary_loops().len(),
            1,
            "only the outer border is left"
        );
    }
}
