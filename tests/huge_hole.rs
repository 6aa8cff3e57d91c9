//! A huge hole is filled or refused within bounded time: above
//! `holefill::limits::LARGEST_HOLE_EDGES` boundary edges it is left open at once.

/// A flat annulus whose inner loop has `n` edges (the hole) and whose outer border is kept.
fn annulus(n: u32) -> holefill::Mesh {
    let ring = |r: f64| (0..n).map(move |i| {
        let t = std::f64::consts::TAU * i as f64 / n as f64;
        [r * t.cos(), r * t.sin(), 0.0]
    });
    let positions: Vec<[f64; 3]> = ring(1.0).chain(ring(1.05)).collect();
    let mut triangles = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.push([i, n + i, n + j]);
        triangles.push([i, n + j, j]);
    }
    holefill::Mesh::new(positions, triangles).unwrap()
}

#[test]
fn a_hole_of_100000_edges_is_refused_at_once_with_the_reason() {
    use holefill::{fill_holes, FillOptions, HoleStatus};
    let mesh = annulus(100_000);
    let options = FillOptions { keep_borders: true, ..FillOptions::default() };
    let (out, report) = fill_holes(&mesh, &options).unwrap();
    assert_eq!(out, mesh, "nothing is added");
    let inner: Vec<_> = report.holes.iter().filter(|h| matches!(h.status, HoleStatus::LeftOpen { .. })).collect();
    assert_eq!(inner.len(), 1);
    let HoleStatus::LeftOpen { reason } = &inner[0].status else { unreachable!() };
    assert!(reason.starts_with("100000 boundary edges exceed the 20000"), "{reason}");
}

#[test]
fn a_hole_below_the_limit_is_still_filled() {
    use holefill::{fill_holes, FillOptions};
    let mesh = annulus(2_000);
    let (_, report) = fill_holes(&mesh, &FillOptions { keep_borders: true, ..FillOptions::default() }).unwrap();
    assert_eq!(report.filled(), 1);
}
