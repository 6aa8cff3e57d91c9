//! The fuzz targets of holefill: how bytes become an input of each target, and the
//! invariants every output must keep. Shared by the coverage-guided libFuzzer targets of
//! this crate (`fuzz_targets/`, nightly) and the stable mutation fuzzer of `make test`
//! (`tests/fuzz.rs`, which includes this file as a module), so both check the same things.
//!
//! A target returns `Err(problem)` when an output breaks an invariant; a panic is a crash.

use holefill::io::{read_mesh_from_bytes, write_mesh_to_bytes, Format};
use holefill::{clean, fill_holes, repair, CleanOptions, FillOptions, Mesh, RepairOptions};

/// A mesh from arbitrary bytes: a vertex count, positions from a palette of awkward
/// values (or raw f64 bits), then triangles (index bytes 0xff and 0xfe are -1 and `n`, out of
/// range; the others are taken modulo `n`). Validation refuses what is invalid; everything
/// else is a mesh the stages must handle.
pub fn mesh_from_bytes(data: &[u8]) -> Option<Mesh> {
    const PALETTE: [f64; 12] = [0.0, 1.0, -1.0, 0.5, 2.0, 1e-12, -1e-12, 1e-9, 1e9, -1e9, 1.0 + 1e-12, 3.0];
    let mut bytes = data.iter().copied();
    let n = (bytes.next()? as usize % 40) + 1;
    let mut positions = Vec::with_capacity(n);
    for _ in 0..n {
        let mut p = [0.0; 3];
        for c in &mut p {
            let b = bytes.next().unwrap_or(0);
            *c = if b == 0xff {
                let mut raw = [0u8; 8];
                for r in &mut raw {
                    *r = bytes.next().unwrap_or(0);
                }
                f64::from_le_bytes(raw)
            } else {
                PALETTE[b as usize % PALETTE.len()] * (1 + (b as usize / PALETTE.len()) % 4) as f64
            };
        }
        positions.push(p);
    }
    let rest: Vec<u8> = bytes.collect();
    let triangles: Vec<[i64; 3]> = rest
        .chunks_exact(3)
        .map(|t| {
            [t[0], t[1], t[2]].map(|i| match i {
                0xff => -1,
                0xfe => n as i64,
                _ => (i as usize % n) as i64,
            })
        })
        .collect();
    Mesh::from_indices(positions, &triangles).ok()
}

/// The invariant of a mesh that a stage returned: it validates.
fn check_output(stage: &str, out: &Mesh) -> Result<(), String> {
    out.validate().map_err(|e| format!("{stage} returned an invalid mesh: {e}"))
}

/// The invariant of an error: one line, not empty.
pub fn check_message(stage: &str, message: &str) -> Result<(), String> {
    if message.is_empty() || message.contains('\n') {
        return Err(format!("{stage}: error message is not one line: {message:?}"));
    }
    Ok(())
}

/// Reads `data` as `format`; a mesh read must validate and round-trip through the writer
/// (same triangles, except STL, which welds by position).
pub fn read_target(format: Format, data: &[u8]) -> Result<(), String> {
    match read_mesh_from_bytes(data, format) {
        Err(e) => check_message("read", &e.to_string()),
        Ok(file) => {
            check_output("read", &file.mesh)?;
            let bytes = match write_mesh_to_bytes(&file, format, false) {
                Ok(bytes) => bytes,
                // a refusal in one line is fine (binary STL cannot hold every f64)
                Err(e) => return check_message("write", &e.to_string()),
            };
            let back = read_mesh_from_bytes(&bytes, format).map_err(|e| format!("a written mesh does not read back: {e}"))?;
            if back.mesh.triangles != file.mesh.triangles && format != Format::Stl {
                return Err("a written mesh reads back with other triangles".into());
            }
            Ok(())
        }
    }
}

/// Runs fill (originals kept as the prefix, a valid mesh), clean and repair (valid meshes)
/// on the mesh of `data` ([`mesh_from_bytes`]); errors must be one line.
pub fn mesh_target(data: &[u8]) -> Result<(), String> {
    let Some(mesh) = mesh_from_bytes(data) else { return Ok(()) };
    let options = FillOptions { threads: Some(1), ..FillOptions::default() };
    match fill_holes(&mesh, &options) {
        Ok((out, _)) => {
            check_output("fill_holes", &out)?;
            if out.positions[..mesh.positions.len()] != mesh.positions[..] || out.triangles[..mesh.triangles.len()] != mesh.triangles[..] {
                return Err("fill_holes changed the input's vertices or faces".into());
            }
        }
        Err(e) => check_message("fill_holes", &e.to_string())?,
    }
    match clean(&mesh, &CleanOptions::default()) {
        Ok((out, _)) => {
            if !out.triangles.is_empty() {
                check_output("clean", &out)?;
            }
        }
        Err(e) => check_message("clean", &e.to_string())?,
    }
    match repair(&mesh, &RepairOptions { threads: Some(1), ..RepairOptions::default() }) {
        Ok((out, _)) => {
            if !out.triangles.is_empty() {
                check_output("repair", &out)?;
            }
        }
        Err(e) => check_message("repair", &e.to_string())?,
    }
    Ok(())
}
