//! Integration tests of the cleaning stage: crafted defects, random triangle soups and
//! the shared real models. One module per concern: orientation, non-manifold edges and
//! vertices, duplicate, degenerate and small parts, welding, the options and presets,
//! random soups, and the real models; the helpers and small meshes they share are here.

mod faces;
mod models;
mod nonmanifold;
mod options;
mod orientation;
mod soups;
mod welding;

use holefill::{clean, CleanOptions, CleanReport, HalfEdgeMesh, Mesh, NonManifoldPolicy};

fn mesh(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Mesh {
    Mesh::new(positions.to_vec(), triangles.to_vec()).expect("valid test mesh")
}

fn run(m: &Mesh, options: &CleanOptions) -> (Mesh, CleanReport) {
    clean(m, options).expect("clean succeeds")
}

/// The result is a manifold, consistently oriented surface: the half-edge builder accepts
/// it without splitting anything, and its structure is sound.
fn assert_manifold(m: &Mesh) -> HalfEdgeMesh {
    let he = HalfEdgeMesh::build(m, NonManifoldPolicy::Reject).expect("cleaned mesh is manifold");
    he.check_invariants().expect("half-edge invariants hold");
    assert!(directed_edges_unique(m), "some directed edge is used twice");
    he
}

/// No directed edge is traversed by two faces: every shared edge is run in opposite
/// directions (a consistent orientation) and no edge has more than two faces' worth of
/// the same direction.
fn directed_edges_unique(m: &Mesh) -> bool {
    let mut edges: Vec<(u32, u32)> = m
        .triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .collect();
    let n = edges.len();
    edges.sort_unstable();
    edges.dedup();
    edges.len() == n
}

fn signed_volume(m: &Mesh) -> f64 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| glam::DVec3::from_array(m.positions[v as usize]));
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

fn flipped(t: [u32; 3]) -> [u32; 3] {
    [t[0], t[2], t[1]]
}

/// The same triangle up to rotation of its corners.
fn same_oriented(a: [u32; 3], b: [u32; 3]) -> bool {
    (0..3).any(|r| (0..3).all(|k| a[k] == b[(k + r) % 3]))
}

const SQUARE: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [1.0, 1.0, 0.0],
];

/// A hexagonal fan of six triangles around vertex 0 in the plane z = 0, counter-clockwise.
fn hexagon() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut p = vec![[0.0, 0.0, 0.0]];
    for i in 0..6 {
        let a = std::f64::consts::PI / 3.0 * i as f64;
        p.push([a.cos(), a.sin(), 0.0]);
    }
    let t = (0..6u32).map(|i| [0, 1 + i, 1 + (i + 1) % 6]).collect();
    (p, t)
}

/// A Möbius band of `n` quads (two triangles each), consistently oriented everywhere
/// except where it closes with a half twist.
fn mobius(n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    for i in 0..n {
        let theta = std::f64::consts::TAU * i as f64 / n as f64;
        let (radial, up) = ((theta / 2.0).cos() * 0.3, (theta / 2.0).sin() * 0.3);
        for s in [1.0, -1.0] {
            let r = 1.0 + s * radial;
            p.push([r * theta.cos(), r * theta.sin(), s * up]);
        }
    }
    let (a, b) = (|i: usize| 2 * i as u32, |i: usize| 2 * i as u32 + 1);
    let mut t = Vec::new();
    for i in 0..n {
        // after a full turn the + side of the band is the - side
        let (an, bn) = if i + 1 < n {
            (a(i + 1), b(i + 1))
        } else {
            (b(0), a(0))
        };
        t.push([a(i), b(i), bn]);
        t.push([a(i), bn, an]);
    }
    (p, t)
}
