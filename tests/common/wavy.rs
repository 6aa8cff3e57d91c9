//! The wavy sheet that the fill tests and the fill benchmark share (included by
//! `benches/fill.rs` through its path).

use holefill::Mesh;

/// The height of the wavy sheet of [`wavy_sheet`] over `(x, y)`.
pub fn wave(x: f64, y: f64) -> f64 {
    0.05 * (6.0 * x).sin() * (5.0 * y).cos()
}

/// An open height-field sheet over the unit square, `n × n` quads facing +z (z = 0.05 sin
/// 6x cos 5y): its only loop is its outline of `4 n` edges.
pub fn wavy_sheet(n: usize) -> Mesh {
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let h = 1.0 / n as f64;
    let positions = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| [i as f64 * h, j as f64 * h, wave(i as f64 * h, j as f64 * h)]))
        .collect();
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::new(positions, triangles).expect("a valid grid")
}
