//! Each method's rules on crafted loops: the constrained Delaunay triangulation of an L,
//! the split method on a saddle and on a long loop over three planes, the minimum-weight
//! triangulation of convex polygons.

use crate::{grid_with_hole, mesh};
use glam::DVec3;
use holefill::fill::{cdt, fill_holes, min_weight, split, FillOptions};
use holefill::{detect_holes, self_intersections, FillMethod, HalfEdgeMesh, Mesh, NonManifoldPolicy, Patch};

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
