//! Cleaning before the fill (`clean_first`), and filling after a full cleaning.

use crate::common::{self, pseudo_random};
use holefill::fill::{fill_holes, FillOptions};
use holefill::{clean, detect_holes, CleanOptions, HalfEdgeMesh, Mesh, NonManifoldPolicy};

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
