//! The AFM rules, one step at a time on small planar fronts, and the EAFM corner rule: the
//! three cases.

use crate::assert_planar_fill;
use glam::DVec2;
use holefill::fill::afm::*;

/// A front whose smallest angle, `theta_deg`, is at its last vertex C = (d, 0): a circle
/// of radius 3 with a spike. C's neighbours are B = first point and A = the one before C.
fn spike(theta_deg: f64) -> Vec<[f64; 2]> {
    let (r, alpha, m) = (3.0f64, 0.2f64, 18);
    let mut p: Vec<[f64; 2]> = (0..=m)
        .map(|j| {
            let a = alpha + (std::f64::consts::TAU - 2.0 * alpha) * j as f64 / m as f64;
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    let d = r * alpha.cos() + r * alpha.sin() / (theta_deg.to_radians() / 2.0).tan();
    p.push([d, 0.0]);
    p
}

/// A "room": C = (0, 0) with angle `theta_deg` opening upwards, its neighbours at unit
/// distance, rounded side lobes, and `ceiling` points (right to left) above C. All other
/// angles exceed C's, so C is the first vertex the front advances at; with edge length 1
/// its AFM point PT is (0, 1).
fn room(theta_deg: f64, lobe_height: f64, ceiling: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let h = (theta_deg / 2.0).to_radians();
    let b = [h.sin(), h.cos()];
    let c = lobe_height;
    let right = [
        [b[0] + 0.7, b[1] - 0.05],
        [b[0] + 1.3, b[1] + 0.25],
        [b[0] + 1.6, b[1] + 0.8],
        [b[0] + 1.5, c + 0.7],
        [b[0] + 1.0, c + 0.9],
        [b[0] + 0.5, c + 0.6],
    ];
    let mut p = vec![[0.0, 0.0], b];
    p.extend(right);
    p.extend_from_slice(ceiling);
    p.extend(right.iter().rev().map(|q| [-q[0], q[1]]));
    p.push([-b[0], b[1]]);
    p
}

fn close(p: glam::DVec3, q: [f64; 2]) -> bool {
    (p.truncate() - DVec2::from_array(q)).length() < 1e-9
}

#[test]
fn rule_thresholds() {
    assert_eq!(front_step_rule(60f64.to_radians()), FrontRule::OneTriangle);
    assert_eq!(front_step_rule(75f64.to_radians()), FrontRule::OneTriangle);
    assert_eq!(
        front_step_rule(75.1f64.to_radians()),
        FrontRule::TwoTriangles
    );
    assert_eq!(
        front_step_rule(100f64.to_radians()),
        FrontRule::TwoTriangles
    );
    assert_eq!(
        front_step_rule(134.9f64.to_radians()),
        FrontRule::TwoTriangles
    );
    assert_eq!(
        front_step_rule(135f64.to_radians()),
        FrontRule::ThreeTriangles
    );
    assert_eq!(
        front_step_rule(150f64.to_radians()),
        FrontRule::ThreeTriangles
    );
    assert_eq!(
        front_step_rule(300f64.to_radians()),
        FrontRule::ThreeTriangles
    );
    for rule in [
        FrontRule::OneTriangle,
        FrontRule::TwoTriangles,
        FrontRule::ThreeTriangles,
    ] {
        assert_eq!(rule.triangles(), rule.new_points() + 1);
    }
}

#[test]
fn sixty_degrees_closes_the_gap_with_one_triangle() {
    let p = spike(60.0);
    let n = p.len() as u32;
    let mut front = planar_front(&p, 1.0, false).unwrap();
    let step = front.step().unwrap().unwrap();
    assert_eq!(step.vertex, n - 1);
    assert!((step.angle.to_degrees() - 60.0).abs() < 1e-9);
    assert_eq!(step.applied, Applied::Rule(FrontRule::OneTriangle));
    assert_eq!((step.triangles, step.new_points.len()), (1, 0));
    // (C, B, A): the triangle (A, C, B) in loop order, starting at C
    assert_eq!(front.triangles(), &[[n - 1, 0, n - 2]]);
    assert_eq!(front.fronts(), vec![(0..n - 1).collect::<Vec<u32>>()]);
}

#[test]
fn a_hundred_degrees_makes_two_triangles_and_a_point_on_the_bisector() {
    let p = spike(100.0);
    let n = p.len() as u32;
    let mut front = planar_front(&p, 1.0, false).unwrap();
    let step = front.step().unwrap().unwrap();
    assert_eq!(step.vertex, n - 1);
    assert_eq!(step.applied, Applied::Rule(FrontRule::TwoTriangles));
    assert_eq!((step.triangles, step.new_points.len()), (2, 1));
    let c = p[n as usize - 1];
    let pt = front.points()[step.new_points[0] as usize];
    assert!(
        close(pt, [c[0] - 1.0, 0.0]),
        "PT at distance L on the bisector: {pt}"
    );
    assert_eq!(front.triangles(), &[[n - 1, 0, n], [n - 1, n, n - 2]]);
}

#[test]
fn a_hundred_and_fifty_degrees_makes_three_triangles_and_two_points_on_the_trisectors() {
    let p = spike(150.0);
    let n = p.len() as u32;
    let mut front = planar_front(&p, 1.0, false).unwrap();
    let step = front.step().unwrap().unwrap();
    assert_eq!(step.vertex, n - 1);
    assert_eq!(step.applied, Applied::Rule(FrontRule::ThreeTriangles));
    assert_eq!((step.triangles, step.new_points.len()), (3, 2));
    let c = DVec2::from_array(p[n as usize - 1]);
    let to_b = DVec2::from_array(p[0]) - c;
    for (k, &id) in step.new_points.iter().enumerate() {
        let d = front.points()[id as usize].truncate() - c;
        assert!((d.length() - 1.0).abs() < 1e-9);
        let turn = to_b.angle_to(d).to_degrees();
        assert!(
            (turn - 50.0 * (k + 1) as f64).abs() < 1e-9,
            "trisector {k}: {turn}°"
        );
    }
    assert_eq!(
        front.triangles(),
        &[[n - 1, 0, n], [n - 1, n, n + 1], [n - 1, n + 1, n - 2]]
    );
}

#[test]
fn a_new_point_within_a_quarter_edge_of_a_front_point_merges_into_it() {
    // PT = (0, 1); the ceiling vertex D = (0, 1 + gap) right above it
    for (gap, merges) in [(0.2, true), (0.3, false), (0.24, true), (0.26, false)] {
        let y = 1.0 + gap;
        let ceiling = [[0.9, y], [0.45, y], [0.0, y], [-0.45, y], [-0.9, y]];
        let p = room(100.0, y, &ceiling);
        let d = p.iter().position(|q| *q == [0.0, y]).unwrap() as u32;
        let mut front = planar_front(&p, 1.0, false).unwrap();
        let step = front.step().unwrap().unwrap();
        assert_eq!(step.vertex, 0);
        if merges {
            assert_eq!(
                (step.merged.clone(), step.new_points.len()),
                (vec![d], 0),
                "gap {gap}"
            );
            assert!(
                step.split,
                "merging with a non-adjacent vertex splits the front"
            );
            assert_eq!(front.fronts().len(), 2);
        } else {
            assert_eq!(
                (step.merged.len(), step.new_points.len()),
                (0, 1),
                "gap {gap}"
            );
            assert!(close(
                front.points()[step.new_points[0] as usize],
                [0.0, 1.0]
            ));
        }
        let (points, triangles) = front.run().unwrap();
        let points: Vec<[f64; 2]> = points.iter().map(|q| [q.x, q.y]).collect();
        assert_planar_fill(&p, &points, &triangles);
    }
}

#[test]
fn corner_case_1_pt_bisects_the_pair_and_an_unused_active_point_is_near() {
    // the ceiling edge (0.25, 1.32) -> (-0.45, 1.32) passes 0.32 above PT = (0, 1), PT's
    // foot bisects it, and its end U = (0.25, 1.32) is 0.41 from PT: beyond the merge
    // threshold (0.25) but within the corner reach (0.5)
    let y = 1.32;
    let ceiling = [[0.9, y], [0.25, y], [-0.45, y], [-0.9, y]];
    let p = room(100.0, y, &ceiling);
    let u = p.iter().position(|q| *q == [0.25, y]).unwrap() as u32;
    let mut afm = planar_front(&p, 1.0, false).unwrap();
    let step = afm.step().unwrap().unwrap();
    assert_eq!(
        (step.new_points.len(), step.merged.len()),
        (1, 0),
        "AFM keeps PT"
    );
    let mut eafm = planar_front(&p, 1.0, true).unwrap();
    let step = eafm.step().unwrap().unwrap();
    assert_eq!(step.vertex, 0);
    assert_eq!(
        step.corner,
        vec![CornerChoice::ActivePoint {
            point: u,
            bisecting: true
        }]
    );
    assert_eq!(
        (step.new_points.len(), step.merged.clone()),
        (0, vec![u]),
        "EAFM takes U"
    );
    for front in [afm, eafm] {
        let (points, triangles) = front.run().unwrap();
        let points: Vec<[f64; 2]> = points.iter().map(|q| [q.x, q.y]).collect();
        assert_planar_fill(&p, &points, &triangles);
    }
}

#[test]
fn corner_case_2_no_active_point_near_pt_takes_the_farther_midpoint() {
    // a notch W (60°) above C is closed first; its closing triangle leaves the patch edge
    // TR -> TL 0.35 above PT = (0, 1), bisected by PT's foot, with no active point within
    // reach of PT: the midpoint M = (0, 1.35) is 1.1 from the nearest active point and PT
    // only 1.0, so M becomes NP and splits the patch edge
    let (tr, tl) = ([1.1, 1.35], [-1.1, 1.35]);
    let w = [0.0, 1.35 + 1.1 * 60f64.to_radians().tan()];
    let h = 60f64.to_radians();
    let b = [h.sin(), h.cos()];
    let right = [
        [1.5, 0.65],
        [2.0, 0.95],
        [2.3, 1.4],
        [2.3, 1.9],
        [2.0, 2.25],
        [1.6, 2.2],
    ];
    let mut p = vec![[0.0, 0.0], b];
    p.extend(right);
    p.extend([tr, w, tl]);
    p.extend(right.iter().rev().map(|q| [-q[0], q[1]]));
    p.push([-b[0], b[1]]);
    let (tr_id, w_id, tl_id) = (8u32, 9u32, 10u32);
    assert_eq!(p[w_id as usize], w);
    for eafm in [false, true] {
        let mut front = planar_front(&p, 1.0, eafm).unwrap();
        let first = front.step().unwrap().unwrap();
        assert_eq!(
            (first.vertex, first.applied),
            (w_id, Applied::Rule(FrontRule::OneTriangle))
        );
        let step = front.step().unwrap().unwrap();
        assert_eq!(step.vertex, 0);
        assert!((step.angle.to_degrees() - 120.0).abs() < 1e-9);
        assert_eq!(step.new_points.len(), 1);
        let np = front.points()[step.new_points[0] as usize];
        if eafm {
            assert_eq!(step.corner, vec![CornerChoice::Midpoint(tr_id, tl_id)]);
            assert!(close(np, [0.0, 1.35]), "NP is the midpoint: {np}");
            assert!(step.split, "NP on the front edge splits the front");
            // the notch's triangle was split at M
            assert!(front
                .triangles()
                .contains(&[tl_id, step.new_points[0], w_id]));
        } else {
            assert!(close(np, [0.0, 1.0]), "AFM keeps PT: {np}");
            assert!(!step.split);
        }
        let (points, triangles) = front.run().unwrap();
        let points: Vec<[f64; 2]> = points.iter().map(|q| [q.x, q.y]).collect();
        assert_planar_fill(&p, &points, &triangles);
    }
}

#[test]
fn corner_case_3_pt_does_not_bisect_the_pair_and_its_nearer_end_is_taken() {
    // the ceiling dips to D = (0, 1.4): both edges at D lead away from PT = (0, 1), so PT's
    // foot falls on their end D, 0.4 from PT (beyond the merge threshold, within reach)
    let ceiling = [[0.9, 1.7], [0.6, 1.7], [0.0, 1.4], [-0.6, 1.7], [-0.9, 1.7]];
    let p = room(100.0, 1.7, &ceiling);
    let d = p.iter().position(|q| *q == [0.0, 1.4]).unwrap() as u32;
    let mut afm = planar_front(&p, 1.0, false).unwrap();
    let step = afm.step().unwrap().unwrap();
    assert_eq!(
        (step.new_points.len(), step.merged.len()),
        (1, 0),
        "AFM keeps PT"
    );
    let mut eafm = planar_front(&p, 1.0, true).unwrap();
    let step = eafm.step().unwrap().unwrap();
    assert_eq!(
        step.corner,
        vec![CornerChoice::ActivePoint {
            point: d,
            bisecting: false
        }]
    );
    assert_eq!((step.new_points.len(), step.merged.clone()), (0, vec![d]));
    // far from every front, the rule does not apply
    let far = room(100.0, 2.5, &[[0.9, 2.5], [0.0, 2.5], [-0.9, 2.5]]);
    let mut front = planar_front(&far, 1.0, true).unwrap();
    let step = front.step().unwrap().unwrap();
    assert!(step.corner.is_empty() && step.new_points.len() == 1);
    for front in [afm, eafm] {
        let (points, triangles) = front.run().unwrap();
        let points: Vec<[f64; 2]> = points.iter().map(|q| [q.x, q.y]).collect();
        assert_planar_fill(&p, &points, &triangles);
    }
}
