//! Readers and writers: round trips of geometry and of every attribute kind, the shared
//! models against the reference OBJ parser, broken and hostile input.

mod common;

use holefill::io::{read_mesh, read_mesh_from_bytes, write_mesh, write_mesh_to_bytes, Column, Format, Property};
use holefill::{Attributes, Mesh, MeshFile};
use proptest::prelude::*;

fn tetrahedron() -> Mesh {
    Mesh::new(
        vec![[0.1, -1e-7, 12345.678901234567], [1.0 / 3.0, 0.0, 0.0], [0.0, 1e-300, -0.0], [0.0, 0.0, 1.0]],
        vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    )
    .unwrap()
}

fn property(key: &str, names: &[&str], values: Column) -> Property {
    Property { key: key.into(), names: names.iter().map(|s| s.to_string()).collect(), values }
}

/// Every attribute kind PLY holds, in several types.
fn rich() -> MeshFile {
    let vertex = vec![
        property("color", &["red", "green", "blue", "alpha"], Column::U8((0..16).map(|i| (i * 17) as u8).collect())),
        property("normal", &["nx", "ny", "nz"], Column::F32((0..12).map(|i| i as f32 / 7.0).collect())),
        property("uv", &["texture_u", "texture_v"], Column::F64((0..8).map(|i| i as f64 / 3.0).collect())),
        property("quality", &["quality"], Column::F64(vec![0.5, -1.0, 1e-30, 7.0])),
        property("confidence", &["confidence"], Column::I16(vec![-3, 0, 300, 32767])),
        property("label", &["label"], Column::U32(vec![1, 2, 4_000_000_000, 0])),
        property("flag", &["flag"], Column::I8(vec![-1, 0, 1, 127])),
    ];
    let face = vec![
        property("color", &["red", "green", "blue"], Column::U8((0..12).map(|i| (i * 20) as u8).collect())),
        property("segment", &["segment"], Column::I32(vec![-5, 0, 5, 1 << 30])),
    ];
    let texcoords: Vec<[f64; 2]> = (0..12).map(|i| [i as f64 * 0.125, 1.0 - i as f64 * 0.0625]).collect();
    let corner_texcoords = vec![[0, 1, 2], [3, 4, 5], [6, 7, 8], [9, 10, 11]];
    MeshFile { mesh: tetrahedron(), attributes: Attributes { vertex, face, texcoords, corner_texcoords } }
}

/// The texture coordinate of every face corner (what per-corner round trips must keep).
fn corner_uvs(a: &Attributes) -> Vec<[f64; 2]> {
    a.corner_texcoords.iter().flatten().map(|&t| a.texcoords[t as usize]).collect()
}

#[test]
fn ply_keeps_every_property_with_its_type() {
    let file = rich();
    for ascii in [false, true] {
        let bytes = write_mesh_to_bytes(&file, Format::Ply, ascii).unwrap();
        let back = read_mesh_from_bytes(&bytes, Format::Ply).unwrap();
        assert_eq!(back.mesh, file.mesh, "ascii={ascii}");
        assert_eq!(back.attributes.vertex, file.attributes.vertex, "ascii={ascii}");
        assert_eq!(back.attributes.face, file.attributes.face, "ascii={ascii}");
        assert_eq!(corner_uvs(&back.attributes), corner_uvs(&file.attributes), "ascii={ascii}");
    }
}

#[test]
fn obj_keeps_colours_normals_and_corner_texcoords() {
    let mut file = rich();
    file.attributes.vertex.retain(|p| p.key == "color" || p.key == "normal");
    let bytes = write_mesh_to_bytes(&file, Format::Obj, false).unwrap();
    let back = read_mesh_from_bytes(&bytes, Format::Obj).unwrap();
    assert_eq!(back.mesh, file.mesh);
    // OBJ colours are 0..1 floats: the uchar colours come back divided by 255 (alpha dropped)
    let color = back.attributes.vertex_property("color").unwrap();
    let Column::F64(values) = &color.values else { panic!("OBJ colours are f64") };
    let Column::U8(original) = &file.attributes.vertex[0].values else { unreachable!() };
    for v in 0..4 {
        for k in 0..3 {
            assert_eq!(values[v * 3 + k], original[v * 4 + k] as f64 / 255.0);
        }
    }
    let normal = back.attributes.vertex_property("normal").unwrap();
    let Column::F32(original) = &file.attributes.vertex[1].values else { unreachable!() };
    assert_eq!(normal.values, Column::F64(original.iter().map(|&x| x as f64).collect()));
    assert_eq!(back.attributes.texcoords, file.attributes.texcoords);
    assert_eq!(back.attributes.corner_texcoords, file.attributes.corner_texcoords);
    assert!(back.attributes.face.is_empty(), "OBJ has no face properties");
}

#[test]
fn obj_writes_per_vertex_uv_as_corner_texcoords() {
    let mut file = rich();
    file.attributes.vertex.retain(|p| p.key == "uv");
    file.attributes.texcoords.clear();
    file.attributes.corner_texcoords.clear();
    let back = read_mesh_from_bytes(&write_mesh_to_bytes(&file, Format::Obj, false).unwrap(), Format::Obj).unwrap();
    let uv = &file.attributes.vertex[0].values;
    for (f, t) in file.mesh.triangles.iter().enumerate() {
        for (&v, &corner) in t.iter().zip(&back.attributes.corner_texcoords[f]) {
            let got = back.attributes.texcoords[corner as usize];
            assert_eq!(got, [uv.get(v as usize * 2), uv.get(v as usize * 2 + 1)]);
        }
    }
}

#[test]
fn off_keeps_colours_and_normals() {
    let mut file = rich();
    file.attributes.vertex.retain(|p| p.key == "color" || p.key == "normal");
    file.attributes.face.clear();
    file.attributes.texcoords.clear();
    file.attributes.corner_texcoords.clear();
    let bytes = write_mesh_to_bytes(&file, Format::Off, false).unwrap();
    assert!(bytes.starts_with(b"CNOFF\n"));
    let back = read_mesh_from_bytes(&bytes, Format::Off).unwrap();
    assert_eq!(back.mesh, file.mesh);
    let color = back.attributes.vertex_property("color").unwrap();
    assert_eq!(color, &file.attributes.vertex[0], "integer colours come back as uchar");
    let normal = back.attributes.vertex_property("normal").unwrap();
    let Column::F32(original) = &file.attributes.vertex[1].values else { unreachable!() };
    assert_eq!(normal.values, Column::F64(original.iter().map(|&x| x as f64).collect()));
}

#[test]
fn geometry_round_trips_bit_for_bit() {
    let file = MeshFile { mesh: tetrahedron(), attributes: Attributes::default() };
    for format in [Format::Obj, Format::Ply, Format::Off] {
        for ascii in [false, true] {
            let back = read_mesh_from_bytes(&write_mesh_to_bytes(&file, format, ascii).unwrap(), format).unwrap();
            assert_eq!(back.mesh.triangles, file.mesh.triangles);
            for (a, b) in back.mesh.positions.iter().flatten().zip(file.mesh.positions.iter().flatten()) {
                assert_eq!(a.to_bits(), b.to_bits(), "{format:?} ascii={ascii}");
            }
        }
    }
    // STL stores float32 and merges identical corners again
    for ascii in [false, true] {
        let back = read_mesh_from_bytes(&write_mesh_to_bytes(&file, Format::Stl, ascii).unwrap(), Format::Stl).unwrap();
        assert_eq!(back.mesh.positions.len(), 4);
        for (s, t) in back.mesh.triangles.iter().zip(&file.mesh.triangles) {
            for k in 0..3 {
                let (a, b) = (back.mesh.positions[s[k] as usize], file.mesh.positions[t[k] as usize]);
                let tolerance = if ascii { 0.0 } else { 1e-3 };
                assert!((0..3).all(|i| (a[i] - b[i]).abs() <= tolerance), "{a:?} {b:?}");
            }
        }
    }
}

#[test]
fn shared_models_agree_with_the_reference_parser() {
    let Some(dir) = common::shared_models_dir() else {
        eprintln!("skipping: ../shared/data/models not found");
        return;
    };
    let mut names: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.path()).collect();
    names.retain(|p| p.extension().is_some_and(|e| e == "obj"));
    assert!(names.len() >= 11);
    for path in names {
        let reference = common::parse_obj(&std::fs::read_to_string(&path).unwrap());
        let file = read_mesh(&path).unwrap();
        assert_eq!(file.mesh, reference, "{}", path.display());
        // through every writer and back
        for format in [Format::Ply, Format::Off, Format::Obj] {
            let back = read_mesh_from_bytes(&write_mesh_to_bytes(&file, format, false).unwrap(), format).unwrap();
            assert_eq!(back.mesh, file.mesh, "{} as {format:?}", path.display());
        }
    }
}

#[test]
fn spot_keeps_its_texture_coordinates_per_corner() {
    let Some(dir) = common::shared_models_dir() else {
        eprintln!("skipping: ../shared/data/models not found");
        return;
    };
    let file = read_mesh(dir.join("spot.obj")).unwrap();
    assert_eq!(file.mesh.positions.len(), 2930);
    assert_eq!(file.attributes.texcoords.len(), 3225);
    assert_eq!(file.attributes.corner_texcoords.len(), 5856);
    assert!(file.attributes.corner_texcoords.iter().flatten().all(|&t| t >= 0));
    let ply = read_mesh_from_bytes(&write_mesh_to_bytes(&file, Format::Ply, false).unwrap(), Format::Ply).unwrap();
    assert_eq!(corner_uvs(&ply.attributes), corner_uvs(&file.attributes));
}

#[test]
fn hostile_counts_fail_fast_without_allocating() {
    let cases: [(&[u8], Format, &str); 4] = [
        (b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0", Format::Ply, "expected 1000000000000 vertices, got 0"),
        (b"ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n", Format::Ply, "expected 1000000000000 vertices, got 1"),
        (b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement face 1000000000000\nproperty list uint int vertex_indices\nend_header\n\0\0\0\0\0\0\0\0\0\0\0\0\xff\xff\xff\xff", Format::Ply, "expected 1000000000000 faces, got 0"),
        (b"OFF\n1000000000000 1000000000000 0\n0 0 0\n", Format::Off, "expected 1000000000000 vertices, got 1"),
    ];
    for (data, format, expected) in cases {
        let err = read_mesh_from_bytes(data, format).unwrap_err().to_string();
        assert!(err.contains(expected), "{err}");
    }
}

#[test]
fn file_errors_name_the_file_on_one_line() {
    let dir = std::env::temp_dir().join(format!("holefill-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = read_mesh(dir.join("nope.ply")).unwrap_err().to_string();
    assert!(missing.starts_with("cannot read '") && missing.ends_with("nope.ply': no such file"), "{missing}");
    std::fs::write(dir.join("bad.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").unwrap();
    let bad = read_mesh(dir.join("bad.obj")).unwrap_err().to_string();
    assert!(bad.ends_with("face 0 uses vertex 4 (1-based), but the file has only 3 vertices"), "{bad}");
    // a write that fails leaves neither a file nor a temporary
    let file = MeshFile { mesh: tetrahedron(), attributes: Attributes::default() };
    let err = write_mesh(dir.join("missing").join("out.ply"), &file, false).unwrap_err().to_string();
    assert!(err.contains("does not exist"), "{err}");
    let mut broken = file.clone();
    broken.attributes.vertex.push(property("q", &["q"], Column::F64(vec![1.0])));
    assert!(write_mesh(dir.join("out.ply"), &broken, false).is_err());
    write_mesh(dir.join("ok.ply"), &file, false).unwrap();
    let mut left: Vec<String> =
        std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
    left.sort();
    assert_eq!(left, ["bad.obj", "ok.ply"]);
    assert_eq!(read_mesh(dir.join("ok.ply")).unwrap(), file);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_cancelled_write_leaves_nothing() {
    let dir = std::env::temp_dir().join(format!("holefill-io-cancel-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = MeshFile { mesh: tetrahedron(), attributes: Attributes::default() };
    let flag = holefill::cancel::Cancel::new();
    flag.cancel();
    let err = flag.run(|| write_mesh(dir.join("out.ply"), &file, false)).unwrap_err().to_string();
    assert!(err.contains("out.ply") && err.contains("cancelled"), "{err}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    // not cancelled, the same write is made
    holefill::cancel::Cancel::new().run(|| write_mesh(dir.join("out.ply"), &file, false)).unwrap();
    assert_eq!(read_mesh(dir.join("out.ply")).unwrap(), file);
    std::fs::remove_dir_all(&dir).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// Random bytes after each format's magic, and random cuts and flips of valid files,
    /// give an error or a valid mesh; never a panic.
    #[test]
    fn readers_never_panic(prefix in 0usize..6, body in proptest::collection::vec(any::<u8>(), 0..600), cut in 0usize..4000, flip in 0usize..4000) {
        let prefixes: [&[u8]; 6] = [b"", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n", b"ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty uchar x\nproperty short y\nproperty double z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n", b"solid x\n", b"OFF\n", b"v 1 2 3\nf "];
        let mut data = prefixes[prefix].to_vec();
        data.extend_from_slice(&body);
        for format in [Format::Obj, Format::Ply, Format::Stl, Format::Off] {
            if let Ok(file) = read_mesh_from_bytes(&data, format) {
                prop_assert!(file.mesh.validate().is_ok());
            }
            let mut valid = write_mesh_to_bytes(&rich(), format, prefix % 2 == 0).unwrap();
            let n = valid.len();
            valid[flip % n] ^= 0x5a;
            valid.truncate(cut % (n + 1));
            if let Ok(file) = read_mesh_from_bytes(&valid, format) {
                prop_assert!(file.mesh.validate().is_ok());
            }
        }
    }
}
