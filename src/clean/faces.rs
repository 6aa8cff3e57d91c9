//! The face filters of [`clean`](super::clean): degenerate and duplicate faces, and the
//! area that small components are measured by.

use glam::DVec3;

use crate::mesh::topology::bucket_by_key;

/// Keeps the faces `keep(index, face)` accepts, and their input ids in `origin`.
pub(super) fn retain_faces(tris: &mut Vec<[u32; 3]>, origin: &mut Vec<u32>, keep: impl Fn(usize, &[u32; 3]) -> bool) {
    let mut kept = 0;
    for f in 0..tris.len() {
        if keep(f, &tris[f]) {
            tris[kept] = tris[f];
            origin[kept] = origin[f];
            kept += 1;
        }
    }
    tris.truncate(kept);
    origin.truncate(kept);
}

pub(super) fn repeats_vertex(t: &[u32; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[2] == t[0]
}

pub(super) fn triangle_area(positions: &[[f64; 3]], t: &[u32; 3]) -> f64 {
    let [a, b, c] = t.map(|v| DVec3::from_array(positions[v as usize]));
    0.5 * (b - a).cross(c - a).length()
}

/// Whether each face has the same vertex set as an earlier face: faces are bucketed by
/// their smallest vertex, and each bucket sorted by the other two (packed with the face id
/// into one word).
pub(super) fn duplicate_faces(n_vertices: usize, tris: &[[u32; 3]]) -> Vec<bool> {
    let sorted = |f: usize| {
        let mut t = tris[f];
        t.sort_unstable();
        t
    };
    let (start, faces) = bucket_by_key(n_vertices, tris.len(), |f| {
        Some(tris[f].iter().copied().min().unwrap_or(0))
    });
    let mut duplicate = vec![false; tris.len()];
    let mut keys: Vec<u128> = Vec::new();
    for v in 0..n_vertices {
        let bucket = &faces[start[v] as usize..start[v + 1] as usize];
        if bucket.len() < 2 {
            continue;
        }
        keys.clear();
        keys.extend(bucket.iter().map(|&f| {
            let t = sorted(f as usize);
            (t[1] as u128) << 64 | (t[2] as u128) << 32 | f as u128
        }));
        keys.sort_unstable();
        for i in 1..keys.len() {
            if keys[i] >> 32 == keys[i - 1] >> 32 {
                duplicate[keys[i] as u32 as usize] = true;
            }
        }
    }
    duplicate
}
