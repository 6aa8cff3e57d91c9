//! The readers against the crates that could have done the job (tobj, ply-rs, stl_io), on
//! the Stanford bunny (69,451 faces) and a generated 1.2M-face grid, from memory. The
//! project's own readers were chosen because they measured faster here and keep every case
//! the tests check (vertices as stored, tristrips, typed PLY properties, one-line errors that
//! name the record, counts checked against the data before allocating).

use criterion::{criterion_group, criterion_main, Criterion};
use holefill::io::{read_mesh_from_bytes, write_mesh_to_bytes, Format};
use holefill::{Attributes, Mesh, MeshFile};
use std::hint::black_box;
use std::io::Cursor;

/// A wavy `n × n` grid of 2 n² triangles.
fn grid(n: u32) -> Mesh {
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f64 / n as f64, j as f64 / n as f64);
            positions.push([x, y, 0.05 * (12.0 * x).sin() * (9.0 * y).cos()]);
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::new(positions, triangles).unwrap()
}

fn meshes() -> Vec<(&'static str, MeshFile)> {
    let mut out = Vec::new();
    let bunny = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/models/stanford-bunny.obj");
    if let Ok(file) = holefill::read_mesh(&bunny) {
        out.push(("bunny", file));
    } else {
        eprintln!("the bunny is not at {} (../shared); only the generated grid is measured", bunny.display());
    }
    out.push(("grid_1.2M", MeshFile { mesh: grid(775), attributes: Attributes::default() }));
    out
}

fn readers(c: &mut Criterion) {
    for (name, file) in meshes() {
        let obj = write_mesh_to_bytes(&file, Format::Obj, false).unwrap();
        let ply = write_mesh_to_bytes(&file, Format::Ply, false).unwrap();
        let ply_ascii = write_mesh_to_bytes(&file, Format::Ply, true).unwrap();
        let stl = write_mesh_to_bytes(&file, Format::Stl, false).unwrap();
        let mut group = c.benchmark_group(format!("read_{name}"));
        group.sample_size(10);
        group.bench_function("obj_holefill", |b| b.iter(|| read_mesh_from_bytes(black_box(&obj), Format::Obj).unwrap()));
        group.bench_function("obj_tobj", |b| {
            let options = tobj::LoadOptions { triangulate: true, ..Default::default() };
            b.iter(|| tobj::load_obj_buf(&mut Cursor::new(black_box(&obj)), &options, |_| Err(tobj::LoadError::OpenFileFailed)).unwrap())
        });
        for (label, data) in [("ply_binary", &ply), ("ply_ascii", &ply_ascii)] {
            group.bench_function(format!("{label}_holefill"), |b| b.iter(|| read_mesh_from_bytes(black_box(data), Format::Ply).unwrap()));
            group.bench_function(format!("{label}_ply-rs"), |b| {
                let parser = ply_rs::parser::Parser::<ply_rs::ply::DefaultElement>::new();
                b.iter(|| parser.read_ply(&mut Cursor::new(black_box(data))).unwrap())
            });
        }
        group.bench_function("stl_binary_holefill", |b| b.iter(|| read_mesh_from_bytes(black_box(&stl), Format::Stl).unwrap()));
        group.bench_function("stl_binary_stl_io", |b| b.iter(|| stl_io::read_stl(&mut Cursor::new(black_box(&stl))).unwrap()));
        group.finish();
    }
}

fn writers(c: &mut Criterion) {
    for (name, file) in meshes() {
        let mut group = c.benchmark_group(format!("write_{name}"));
        group.sample_size(10);
        for (label, format, ascii) in
            [("obj", Format::Obj, false), ("ply_binary", Format::Ply, false), ("ply_ascii", Format::Ply, true), ("stl_binary", Format::Stl, false)]
        {
            group.bench_function(label, |b| b.iter(|| write_mesh_to_bytes(black_box(&file), format, ascii).unwrap()));
        }
        group.finish();
    }
}

criterion_group!(benches, readers, writers);
criterion_main!(benches);
