//! The shared real models, read by a minimal OBJ reader: beetle's defects counted, every
//! model cleaned to a consistent manifold.

use std::path::PathBuf;

use crate::{assert_manifold, run, signed_volume};
use holefill::{CleanOptions, Mesh};

fn models_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/models");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: ../shared/data/models not found");
        None
    }
}

/// A minimal OBJ reader: `v` and `f` lines, polygons fan-triangulated, `a/b/c` tokens and
/// negative (relative) indices. Positions are not welded.
fn read_obj(path: &std::path::Path) -> Mesh {
    let text = std::fs::read_to_string(path).expect("readable OBJ");
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for line in text.lines() {
        let mut tokens = line.split_whitespace();
        match tokens.next() {
            Some("v") => {
                let c: Vec<f64> = tokens
                    .take(3)
                    .map(|x| x.parse().expect("coordinate"))
                    .collect();
                positions.push([c[0], c[1], c[2]]);
            }
            Some("f") => {
                let polygon: Vec<u32> = tokens
                    .map(|tok| {
                        let i: i64 = tok.split('/').next().unwrap_or("").parse().expect("index");
                        (if i < 0 {
                            positions.len() as i64 + i
                        } else {
                            i - 1
                        }) as u32
                    })
                    .collect();
                for k in 1..polygon.len().saturating_sub(1) {
                    triangles.push([polygon[0], polygon[k], polygon[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Mesh::new(positions, triangles).expect("valid OBJ mesh")
}

#[test]
fn obj_reader_handles_slashes_polygons_and_negative_indices() {
    let path = std::env::temp_dir().join(format!("holefill-clean-{}.obj", std::process::id()));
    std::fs::write(
        &path,
        "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1/1 2//1 3 -1\n",
    )
    .unwrap();
    let m = read_obj(&path);
    std::fs::remove_file(&path).ok();
    assert_eq!(m.positions.len(), 4);
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
}

#[test]
fn beetle_cleans_to_a_consistent_manifold() {
    let Some(dir) = models_dir() else { return };
    let m = read_obj(&dir.join("beetle.obj"));
    assert_eq!(m.triangles.len(), 2053);
    let (out, report) = run(&m, &CleanOptions::default());
    eprintln!("beetle: {report:#?}");
    // The model's README says "33 components, 47 non-manifold edges": 47 edges carry three
    // faces, and the 33 pieces are counted trimesh's way, joining faces only across edges
    // with exactly two faces. Joined across every shared edge there are 2 components.
    assert_eq!(report.illegal_edges, 47);
    assert_eq!(report.manifold_components, 33);
    assert_eq!(report.components, 2);
    assert!(
        report.faces_removed_for_illegal_edges >= 1 && report.faces_removed_for_illegal_edges <= 47
    );
    assert_manifold(&out);
}

#[test]
fn every_model_cleans_to_a_consistent_manifold() {
    let Some(dir) = models_dir() else { return };
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("models folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "obj"))
        .collect();
    entries.sort();
    for path in entries {
        let m = read_obj(&path);
        let (out, report) = run(&m, &CleanOptions::default());
        let he = assert_manifold(&out);
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        eprintln!(
            "{name}: {} -> {} faces, {} components, {} illegal edges, {} flipped, {} boundary loops",
            report.input_faces,
            report.output_faces,
            report.components,
            report.illegal_edges,
            report.faces_flipped,
            he.boundary_loops().len()
        );
        if he.boundary_loops().is_empty() {
            assert!(
                signed_volume(&out) > 0.0,
                "{name}: closed result faces inward"
            );
        }
    }
}
