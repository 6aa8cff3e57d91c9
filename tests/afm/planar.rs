//! Whole planar fills: corners kept, AFM against EAFM, orientation, and bad or random input
//! declined or filled exactly, never a panic.

use crate::{assert_planar_fill, planar_area, polygon_area};
use holefill::fill::afm::*;

/// Samples the polygon with corners `corners` at spacing close to `h`.
fn sampled(corners: &[[f64; 2]], h: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    for i in 0..corners.len() {
        let (a, b) = (corners[i], corners[(i + 1) % corners.len()]);
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let m = (len / h).round().max(1.0) as usize;
        for j in 0..m {
            let t = j as f64 / m as f64;
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    out
}

fn min_angle_deg(points: &[[f64; 2]], triangles: &[[u32; 3]]) -> f64 {
    let mut m = 180.0f64;
    for t in triangles {
        let p = t.map(|i| glam::DVec2::from_array(points[i as usize]));
        for k in 0..3 {
            let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
            m = m.min((b - a).angle_to(c - a).abs().to_degrees());
        }
    }
    m
}

/// Smallest angle of the triangles that touch boundary vertex `corner`.
fn min_angle_at(points: &[[f64; 2]], triangles: &[[u32; 3]], corner: u32) -> f64 {
    let touching: Vec<[u32; 3]> = triangles
        .iter()
        .filter(|t| t.contains(&corner))
        .copied()
        .collect();
    min_angle_deg(points, &touching)
}

#[test]
fn corner_shapes_keep_their_corners_and_area() {
    let star: Vec<[f64; 2]> = (0..10)
        .map(|i| {
            let r = if i % 2 == 0 { 4.0 } else { 1.6 };
            let a = i as f64 * std::f64::consts::PI / 5.0;
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    let shapes: Vec<(&str, Vec<[f64; 2]>)> = vec![
        (
            "L",
            vec![
                [0.0, 0.0],
                [4.0, 0.0],
                [4.0, 1.5],
                [1.5, 1.5],
                [1.5, 4.0],
                [0.0, 4.0],
            ],
        ),
        (
            "notch",
            vec![
                [0.0, 0.0],
                [4.0, 0.0],
                [4.0, 4.0],
                [2.3, 4.0],
                [2.0, 2.0],
                [1.7, 4.0],
                [0.0, 4.0],
            ],
        ),
        ("star", star),
        (
            "wedge 30°",
            vec![[0.0, 0.0], [5.0, 0.0], [5.0 * 0.866, 5.0 * 0.5]],
        ),
    ];
    let (mut afm_min, mut eafm_min) = (f64::INFINITY, f64::INFINITY);
    let (mut afm_slivers, mut eafm_slivers) = (0, 0);
    for (name, corners) in shapes {
        for h in [1.0, 0.5] {
            let poly = sampled(&corners, h);
            // the boundary indices of the shape's corners
            let corner_ids: Vec<u32> = corners
                .iter()
                .map(|c| poly.iter().position(|q| q == c).unwrap() as u32)
                .collect();
            let mut line = format!("{name} h={h}:");
            for eafm in [false, true] {
                let (points, triangles) = advancing_front_planar(&poly, h, eafm).unwrap();
                assert_planar_fill(&poly, &points, &triangles);
                let area = planar_area(&points, &triangles);
                let expected = polygon_area(&poly);
                assert!(
                    (area - expected).abs() < 0.01 * expected,
                    "{name}: area within 1 %"
                );
                for &c in &corner_ids {
                    assert!(
                        triangles.iter().any(|t| t.contains(&c)),
                        "{name}: corner {c} is kept"
                    );
                }
                let corner_min = corner_ids
                    .iter()
                    .map(|&c| min_angle_at(&points, &triangles, c))
                    .fold(f64::INFINITY, f64::min);
                let all_min = min_angle_deg(&points, &triangles);
                let slivers = triangles
                    .iter()
                    .filter(|tri| min_angle_deg(&points, &[**tri]) < 20.0)
                    .count();
                if eafm {
                    eafm_slivers += slivers;
                } else {
                    afm_slivers += slivers;
                }
                if eafm {
                    eafm_min = eafm_min.min(all_min);
                } else {
                    afm_min = afm_min.min(all_min);
                }
                line += &format!(
                    " {} {} triangles, area {area:.4}/{expected:.4}, min angle {all_min:.1}° (at corners {corner_min:.1}°);",
                    if eafm { "EAFM" } else { "AFM" },
                    triangles.len()
                );
            }
            eprintln!("{line}");
        }
    }
    eprintln!(
        "over all shapes: smallest angle AFM {afm_min:.1}°, EAFM {eafm_min:.1}°; \
         triangles with an angle under 20°: AFM {afm_slivers}, EAFM {eafm_slivers}"
    );
    // the corner rule avoids the slivers AFM leaves where the front turns back on itself
    assert!(eafm_min > afm_min && eafm_slivers < afm_slivers);
}

#[test]
fn clockwise_boundaries_fill_clockwise() {
    let mut square = sampled(&[[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [0.0, 3.0]], 0.5);
    square.reverse();
    for eafm in [false, true] {
        let (points, triangles) = advancing_front_planar(&square, 0.5, eafm).unwrap();
        assert_planar_fill(&square, &points, &triangles);
        assert!((planar_area(&points, &triangles) + 9.0).abs() < 1e-9);
    }
}

#[test]
fn bad_planar_input_is_declined_not_a_panic() {
    let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    assert!(advancing_front_planar(&square[..2], 1.0, false).is_err());
    assert!(advancing_front_planar(&[], 1.0, true).is_err());
    for l in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(
            advancing_front_planar(&square, l, false).is_err(),
            "edge length {l}"
        );
    }
    assert!(
        advancing_front_planar(&[[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]], 1.0, false).is_err()
    );
    // a tiny edge length for a big hole would need too many triangles
    assert!(advancing_front_planar(&square, 1e-9, false).is_err());
    // a triangle is its own fill, whatever its angles
    let (_, t) = advancing_front_planar(&[[0.0, 0.0], [10.0, 0.0], [5.0, 0.5]], 1.0, true).unwrap();
    assert_eq!(t.len(), 1);
    // degenerate and self-crossing loops end, filled or declined
    let cases: Vec<Vec<[f64; 2]>> = vec![
        vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]],
        vec![[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]],
        vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        sampled(&[[0.0, 0.0], [4.0, 4.0], [4.0, 0.0], [0.0, 4.0]], 0.5),
    ];
    for p in cases {
        for eafm in [false, true] {
            if let Ok((points, triangles)) = advancing_front_planar(&p, 0.5, eafm) {
                assert!(triangles
                    .iter()
                    .all(|t| t.iter().all(|&i| (i as usize) < points.len())));
            }
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// Random star-shaped polygons (simple by construction): every fill that comes back
    /// is a valid disc covering the polygon exactly.
    #[test]
    fn random_star_polygons_fill_exactly(
        radii in proptest::collection::vec(0.4f64..1.0, 5..40),
        h in 0.05f64..0.4,
        eafm in proptest::bool::ANY,
    ) {
        let n = radii.len();
        let poly: Vec<[f64; 2]> = radii
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                [4.0 * r * a.cos(), 4.0 * r * a.sin()]
            })
            .collect();
        let poly = sampled(&poly, h * 4.0);
        match advancing_front_planar(&poly, h * 4.0, eafm) {
            Ok((points, triangles)) => assert_planar_fill(&poly, &points, &triangles),
            Err(d) => eprintln!("declined: {}", d.reason),
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(128))]
    /// Arbitrary point lists (self-crossing, repeated, collinear): never a panic or a
    /// hang, and any fill that comes back is valid.
    #[test]
    fn arbitrary_planar_input_never_panics(
        raw in proptest::collection::vec((-3i32..3, -3i32..3), 0..12),
        l in 0.2f64..2.0,
        eafm in proptest::bool::ANY,
    ) {
        let poly: Vec<[f64; 2]> = raw.iter().map(|&(x, y)| [x as f64, y as f64]).collect();
        if let Ok((points, triangles)) = advancing_front_planar(&poly, l, eafm) {
            assert_planar_fill(&poly, &points, &triangles);
        }
    }
}
