//! Helpers shared by the Rust integration tests: reading the shared models.
#![allow(dead_code)]

pub mod wavy;

use std::collections::HashMap;
use std::path::PathBuf;

use glam::DVec3;

use holefill::{HalfEdgeMesh, Mesh, NonManifoldPolicy};

/// `../shared/data/models` beside the repository, if it is there.
pub fn shared_models_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/models");
    dir.is_dir().then_some(dir)
}

/// Loads a shared model with vertices welded by identical position, or prints why the
/// test is skipped and returns `None`.
pub fn shared_model(name: &str) -> Option<Mesh> {
    let Some(dir) = shared_models_dir() else {
        eprintln!("skipping: ../shared/data/models not found (tests on real models need it)");
        return None;
    };
    let text = std::fs::read_to_string(dir.join(name)).expect("shared model is readable");
    Some(weld_identical(&parse_obj(&text)))
}

/// A minimal OBJ reader for tests: `v` and `f` lines, `a/b/c` tokens, negative indices,
/// polygons fan-triangulated.
pub fn parse_obj(text: &str) -> Mesh {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.take(3).map(|s| s.parse().expect("coordinate")).collect();
                positions.push([c[0], c[1], c[2]]);
            }
            Some("f") => {
                let idx: Vec<u32> = it
                    .map(|tok| {
                        let i: i64 = tok.split('/').next().unwrap().parse().expect("index");
                        if i < 0 {
                            (positions.len() as i64 + i) as u32
                        } else {
                            (i - 1) as u32
                        }
                    })
                    .collect();
                for k in 1..idx.len().saturating_sub(1) {
                    triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Mesh::new(positions, triangles).expect("valid OBJ")
}

/// Merges vertices with bit-identical positions (the shared OBJ files split vertices along
/// UV seams).
pub fn weld_identical(mesh: &Mesh) -> Mesh {
    let mut map = HashMap::new();
    let mut positions = Vec::new();
    let remap: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let key = p.map(|c| if c == 0.0 { 0u64 } else { c.to_bits() });
            *map.entry(key).or_insert_with(|| {
                positions.push(*p);
                positions.len() as u32 - 1
            })
        })
        .collect();
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| t.map(|v| remap[v as usize]))
        .collect();
    Mesh::new(positions, triangles).expect("welded mesh is valid")
}

/// Euler characteristic `V - E + F` of a mesh, counting only vertices that a face uses.
pub fn euler_characteristic(mesh: &Mesh) -> i64 {
    let mut used = vec![false; mesh.positions.len()];
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(3 * mesh.triangles.len());
    for t in &mesh.triangles {
        for k in 0..3 {
            used[t[k] as usize] = true;
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b)));
        }
    }
    edges.sort_unstable();
    edges.dedup();
    used.iter().filter(|&&u| u).count() as i64 - edges.len() as i64 + mesh.triangles.len() as i64
}

/// The mesh without the vertices no face uses (faces renumbered, order kept).
pub fn compact(mesh: &Mesh) -> Mesh {
    let mut map = vec![u32::MAX; mesh.positions.len()];
    let mut positions = Vec::new();
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| {
            t.map(|v| {
                if map[v as usize] == u32::MAX {
                    map[v as usize] = positions.len() as u32;
                    positions.push(mesh.positions[v as usize]);
                }
                map[v as usize]
            })
        })
        .collect();
    Mesh::new(positions, triangles).expect("compacted mesh is valid")
}

/// Removes a disc of faces grown from face `seed` (Dijkstra over face adjacency by
/// centroid distance) until `share` of the total area is gone. Returns the compacted
/// mesh when the removed region is a topological disc: the rest is manifold, has exactly
/// one boundary loop more than before, and its Euler characteristic is one less. Vertices
/// marked in `keep_away` (e.g. those of faces that already intersect the mesh) must not
/// be touched by a removed face, or the cut fails.
pub fn cut_disc(mesh: &Mesh, seed: usize, share: f64, keep_away: &[bool]) -> Option<Mesh> {
    use holefill::{HalfEdgeMesh, NonManifoldPolicy};
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let he = HalfEdgeMesh::build(mesh, NonManifoldPolicy::Reject).ok()?;
    let loops_before = he.boundary_loops().len();
    let n = he.n_faces();
    let centroid = |f: u32| {
        let [a, b, c] = he.face_vertices(f).map(|v| he.position(v));
        (a + b + c) / 3.0
    };
    let total: f64 = (0..mesh.triangles.len())
        .map(|f| mesh.triangle_area(f))
        .sum();
    let seed = (seed % n) as u32;
    let origin = centroid(seed);
    let mut removed = vec![false; n];
    let mut heap = BinaryHeap::new();
    heap.push((Reverse(0u64), seed));
    let mut area = 0.0;
    while area < share * total {
        let (_, f) = heap.pop()?;
        if removed[f as usize] {
            continue;
        }
        if mesh.triangles[he.input_face(f) as usize]
            .iter()
            .any(|&v| keep_away.get(v as usize) == Some(&true))
        {
            return None;
        }
        removed[f as usize] = true;
        area += mesh.triangle_area(he.input_face(f) as usize);
        for k in 0..3 {
            if let Some(g) = he.face(he.twin(3 * f + k)) {
                if !removed[g as usize] {
                    let d = (centroid(g) - origin).length();
                    heap.push((Reverse(d.to_bits()), g));
                }
            }
        }
    }
    let kept: Vec<[u32; 3]> = (0..n)
        .filter(|&f| !removed[f])
        .map(|f| mesh.triangles[he.input_face(f as u32) as usize])
        .collect();
    let cut = compact(&Mesh::new(mesh.positions.clone(), kept).ok()?);
    let he_cut = HalfEdgeMesh::build(&cut, NonManifoldPolicy::Reject).ok()?;
    (he_cut.boundary_loops().len() == loops_before + 1
        && euler_characteristic(&cut) == euler_characteristic(mesh) - 1)
        .then_some(cut)
}

/// A small deterministic pseudo-random sequence (xorshift64*), for seeds.
pub fn pseudo_random(state: &mut u64) -> u64 {
    *state ^= *state >> 12;
    *state ^= *state << 25;
    *state ^= *state >> 27;
    state.wrapping_mul(0x2545_f491_4f6c_dd1d)
}

/// An icosphere of radius `r`: the icosahedron, each triangle split into four `levels`
/// times, vertices pushed onto the sphere.
pub fn icosphere(levels: u32, r: f64) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut points: Vec<DVec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| DVec3::from_array(*p).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(4 * faces.len());
        for f in &faces {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                m[k] = *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    points.push(((points[a as usize] + points[b as usize]) / 2.0).normalize());
                    points.len() as u32 - 1
                });
            }
            next.push([f[0], m[0], m[2]]);
            next.push([f[1], m[1], m[0]]);
            next.push([f[2], m[2], m[1]]);
            next.push([m[0], m[1], m[2]]);
        }
        faces = next;
    }
    Mesh::new(points.iter().map(|p| (*p * r).to_array()).collect(), faces).unwrap()
}

/// The mesh with every non-manifold vertex split once per fan (as the half-edge builder
/// does), so that a closed model with a pinch vertex (cow.obj has one) is a manifold.
pub fn manifold_version(mesh: &Mesh) -> Mesh {
    let he = HalfEdgeMesh::build(mesh, NonManifoldPolicy::Split).unwrap();
    let triangles = (0..he.n_faces() as u32).map(|f| he.face_vertices(f)).collect();
    Mesh::new(he.positions().to_vec(), triangles).unwrap()
}
