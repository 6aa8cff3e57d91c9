//! Fill benchmarks: a 5,000-edge loop by cdt and auto (the fill alone: the refined and
//! faired patch of such a loop has about 10^6 triangles, which `make bench`'s scaling
//! series measures), and every hole of the bunny with the defaults (alone, and after the
//! non-destructive cleaning, which `clean_first` does).

use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use holefill::{fill_holes, Fairing, FillMethod, FillOptions, Mesh};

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
