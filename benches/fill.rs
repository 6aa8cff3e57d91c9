//! Fill benchmarks: a 5,000-edge loop by cdt and auto (the fill alone: the refined and
//! faired patch of such a loop has about 10^6 triangles, which `make bench`'s scaling
//! series measures), the 500-edge hole of a 300k-face wavy torus (the largest hole of the
//! scale benchmark), the 796-edge outline of a wavy sheet (a pillow behind it, refined and
//! faired), a 464-edge opening full of other parts (given up), and every hole of the bunny
//! with the defaults (alone, and after the non-destructive cleaning, which `clean_first`
//! does).

#[path = "../tests/common/wavy.rs"]
#[allow(dead_code)] // the benchmark uses the sheet, not its height function
mod wavy;

use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use holefill::{fill_holes, Fairing, FillMethod, FillOptions, Mesh};
use wavy::wavy_sheet;

/// An annulus of `n` quads around a wavy 5,000-edge loop (radius 1 with a gentle ripple in
/// z): the hole inside is one big planar-ish loop.
fn big_loop(n: usize) -> Mesh {
    let point = |s: usize, r: f64| {
        let a = std::f64::consts::TAU * s as f64 / n as f64;
        [r * a.cos(), r * a.sin(), 0.02 * (5.0 * a).sin()]
    };
    let mut positions: Vec<[f64; 3]> = (0..n).map(|s| point(s, 1.0)).collect();
    positions.extend((0..n).map(|s| point(s, 1.01)));
    let mut triangles = Vec::with_capacity(2 * n);
    for s in 0..n {
        let t = (s + 1) % n;
        let (a, b, c, d) = (s as u32, t as u32, (n + t) as u32, (n + s) as u32);
        triangles.push([b, a, d]);
        triangles.push([b, d, c]);
    }
    Mesh::new(positions, triangles).expect("valid annulus")
}

/// The wavy torus of the Python scale benchmark (`holefill_rs.bench.scale`), a grid of
/// `2m × m` quads each split in two with its tube's radius rippled, here with one disc of
/// grid cells of radius `rho` cut out (a loop of about `8 rho` edges): about 300,000 faces
/// with a 500-edge hole for `m = 285, rho = 62.5`.
fn wavy_torus_with_hole(m: usize, rho: f64) -> Mesh {
    let n = 2 * m;
    let (big, small) = (1.0, 0.4);
    let mut positions = Vec::with_capacity(n * m);
    for i in 0..n {
        for j in 0..m {
            let (u, w) = (std::f64::consts::TAU * i as f64 / n as f64, std::f64::consts::TAU * j as f64 / m as f64);
            let tube = small * (1.0 + 0.08 * (7.0 * u).sin() * (5.0 * w).sin());
            positions.push([(big + tube * w.cos()) * u.cos(), (big + tube * w.cos()) * u.sin(), tube * w.sin()]);
        }
    }
    let id = |i: usize, j: usize| ((i % n) * m + j % m) as u32;
    let (ci, cj) = (n as f64 / 3.0, m as f64 / 3.0);
    let mut triangles = Vec::with_capacity(2 * n * m);
    for i in 0..n {
        for j in 0..m {
            if (i as f64 - ci).hypot(j as f64 - cj) <= rho {
                continue;
            }
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::new(positions, triangles).expect("valid torus")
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

/// A unit sphere of 464 longitudes and 40 rings open below z = −0.6 (one 464-edge loop),
/// with `posts` closed tall ellipsoids standing in the opening (a ring of eight and one in
/// the middle, as a car's wheels and axles in its underside) or none.
fn body_with_posts(posts: bool) -> Mesh {
    let (segments, rows) = (464, 40);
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
    if posts {
        for k in 0..8 {
            let a = std::f64::consts::TAU * k as f64 / 8.0;
            let c = [0.62 * a.cos(), 0.62 * a.sin(), -0.6];
            add_ellipsoid(&mut positions, &mut triangles, c, [0.12, 0.12, 0.72], 8);
        }
        add_ellipsoid(&mut positions, &mut triangles, [0.0, 0.0, -0.6], [0.12, 0.12, 1.5], 8);
    }
    Mesh::new(positions, triangles).expect("valid body")
}

/// A minimal OBJ reader (`v` and `f` lines), welding identical positions.
fn load_obj(path: &PathBuf) -> Option<Mesh> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut positions = Vec::new();
    let mut map = std::collections::HashMap::new();
    let mut remap = Vec::new();
    let mut triangles = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.take(3).filter_map(|s| s.parse().ok()).collect();
                let p = [c[0], c[1], c[2]];
                let key = p.map(|x| if x == 0.0 { 0 } else { x.to_bits() });
                let id = *map.entry(key).or_insert_with(|| {
                    positions.push(p);
                    positions.len() as u32 - 1
                });
                remap.push(id);
            }
            Some("f") => {
                let idx: Vec<u32> = it
                    .filter_map(|tok| tok.split('/').next()?.parse::<i64>().ok())
                    .map(|i| {
                        if i < 0 {
                            (remap.len() as i64 + i) as usize
                        } else {
                            (i - 1) as usize
                        }
                    })
                    .map(|i| remap[i])
                    .collect();
                for k in 1..idx.len().saturating_sub(1) {
                    triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Mesh::new(positions, triangles).ok()
}

fn bench_fill(c: &mut Criterion) {
    let ring = big_loop(5000);
    for method in [FillMethod::Cdt, FillMethod::Auto] {
        let options = FillOptions {
            method,
            keep_borders: true,
            refine: false,
            fairing: Fairing::None,
            ..FillOptions::default()
        };
        c.bench_function(&format!("fill 5000-edge loop, unrefined ({})", method.name()), |b| {
            b.iter(|| fill_holes(&ring, &options).expect("fills"))
        });
    }
    let torus = wavy_torus_with_hole(285, 62.5);
    let one_thread = FillOptions {
        threads: Some(1),
        ..FillOptions::default()
    };
    c.bench_function("fill the 500-edge hole of a 300k-face wavy torus (auto, one thread)", |b| {
        b.iter(|| fill_holes(&torus, &one_thread).expect("fills"))
    });
    let sheet = wavy_sheet(199);
    c.bench_function("fill the 796-edge outline of a wavy sheet (auto)", |b| {
        b.iter(|| fill_holes(&sheet, &FillOptions::default()).expect("fills"))
    });
    for posts in [false, true] {
        let body = body_with_posts(posts);
        let what = if posts { "give up a 464-edge opening holding nine posts" } else { "fill the same opening without posts" };
        c.bench_function(&format!("{what} (auto)"), |b| {
            b.iter(|| fill_holes(&body, &FillOptions::default()).expect("fills"))
        });
    }
    let bunny =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/models/stanford-bunny.obj");
    match load_obj(&bunny) {
        Some(mesh) => {
            let options = FillOptions::default();
            c.bench_function("fill all holes of the bunny (auto)", |b| {
                b.iter(|| fill_holes(&mesh, &options).expect("fills"))
            });
            // what Python's fill_holes does by default: clean first (skipped when it would
            // change nothing, as for the bunny)
            let cleaning_first = FillOptions {
                clean_first: true,
                ..FillOptions::default()
            };
            c.bench_function("clean and fill all holes of the bunny (auto)", |b| {
                b.iter(|| fill_holes(&mesh, &cleaning_first).expect("fills"))
            });
        }
        None => eprintln!("skipping the bunny: {} not found", bunny.display()),
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench_fill
}
criterion_main!(benches);
