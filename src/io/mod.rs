//! Reading and writing meshes with what they carry: OBJ, PLY, STL and OFF.
//!
//! [`read_mesh`] reads a file into a [`MeshFile`] (a validated [`Mesh`] and its
//! [`Attributes`]); [`write_mesh`] writes one atomically (a temporary file in the
//! destination's directory, then a rename), so that a failed write leaves no partial
//! output and an existing file untouched. [`read_mesh_from_bytes`] and
//! [`write_mesh_to_bytes`] do the same on memory.
//!
//! What every reader keeps: the vertices exactly as the file lists them (order, values,
//! unreferenced ones; STL, which has no indices, merges bit-identical corners); polygons
//! fan-triangulated around their first corner, fan triangles that repeat a corner dropped;
//! per-vertex colours, normals, texture coordinates and every other scalar property with its
//! stored type (PLY), `v x y z r g b` colours, `vn` normals and `vt` corner texture
//! coordinates (OBJ), COFF colours and NOFF normals (OFF). A header that announces more
//! records than the file can hold fails before anything is allocated for them. Every error
//! is one line: `cannot read 'scan.ply': file is truncated (expected 1200 vertices, got 37)`.
//!
//! ```
//! use holefill::io::{read_mesh_from_bytes, write_mesh_to_bytes, Format};
//! let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
//! let file = read_mesh_from_bytes(obj, Format::Obj).unwrap();
//! assert_eq!(file.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
//! let ply = write_mesh_to_bytes(&file, Format::Ply, false).unwrap();
//! assert_eq!(read_mesh_from_bytes(&ply, Format::Ply).unwrap(), file);
//! ```

mod announced;
mod column;
mod obj;
mod off;
mod ply;
mod stl;
mod text;

use std::io::Write;
use std::path::Path;

pub use announced::announced_counts;
pub use column::{Column, ScalarType};

use crate::error::{Error, Result};
use crate::mesh::Mesh;

/// The file formats, chosen by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// Stanford PLY (`.ply`), ASCII or binary.
    Ply,
    /// STL (`.stl`), ASCII or binary.
    Stl,
    /// Object File Format (`.off`).
    Off,
}

impl Format {
    /// Every format with its extension, in the order messages list them.
    pub const ALL: [(Format, &'static str); 4] =
        [(Format::Obj, ".obj"), (Format::Ply, ".ply"), (Format::Stl, ".stl"), (Format::Off, ".off")];

    /// The format of a file name's extension (case-insensitive), or an error naming the
    /// supported ones.
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy().to_lowercase()))
            .unwrap_or_default();
        Format::ALL.iter().find(|(_, e)| *e == ext).map(|(f, _)| *f).ok_or_else(|| {
            let shown = if ext.is_empty() { "no extension".to_string() } else { format!("extension '{ext}'") };
            let names: Vec<&str> = Format::ALL.iter().map(|(_, e)| *e).collect();
            Error::Parse(format!("unknown format ({shown}; supported: {})", names.join(", ")))
        })
    }
}

/// One attribute: a column of values with `width` values per row (`rows = len / width`).
#[derive(Debug, Clone, PartialEq)]
pub struct Property {
    /// The canonical key (`color`, `normal`, `uv`, or the property's own name).
    pub key: String,
    /// The names the values were stored under, one per value of a row (`["red", "green",
    /// "blue"]`); writers use them for the output.
    pub names: Vec<String>,
    /// The values, row after row, in their stored type.
    pub values: Column,
}

impl Property {
    /// Values per row.
    pub fn width(&self) -> usize {
        self.names.len().max(1)
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.values.len() / self.width()
    }
}

/// What a mesh carries besides positions and triangles (see `holefill_rs.attributes` for the
/// canonical keys). Face properties have one row per triangle (a polygon's values repeat on
/// each of its triangles); `corner_texcoords` holds one index into `texcoords` per triangle
/// corner, `-1` where a corner has none.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Attributes {
    /// Per-vertex properties, one row per vertex.
    pub vertex: Vec<Property>,
    /// Per-face properties, one row per triangle.
    pub face: Vec<Property>,
    /// Texture coordinates that triangle corners refer to.
    pub texcoords: Vec<[f64; 2]>,
    /// Per triangle, the index into `texcoords` of each corner (`-1`: none).
    pub corner_texcoords: Vec<[i64; 3]>,
}

impl Attributes {
    /// The vertex property with canonical key `key`.
    pub fn vertex_property(&self, key: &str) -> Option<&Property> {
        self.vertex.iter().find(|p| p.key == key)
    }

    /// True when nothing besides positions and triangles is carried.
    pub fn is_empty(&self) -> bool {
        self.vertex.is_empty() && self.face.is_empty() && self.corner_texcoords.is_empty()
    }

    /// Checks that every property has one row per vertex or triangle and that corner indices
    /// are in range.
    pub fn check(&self, vertices: usize, triangles: usize) -> Result<()> {
        for (what, props, count) in [("vertex", &self.vertex, vertices), ("face", &self.face, triangles)] {
            for p in props {
                if p.values.len() != p.width() * count {
                    return Err(Error::Parse(format!(
                        "{what} attribute '{}' has {} values for {count} {what}s of width {}",
                        p.key,
                        p.values.len(),
                        p.width()
                    )));
                }
            }
        }
        if !self.corner_texcoords.is_empty() {
            if self.corner_texcoords.len() != triangles {
                return Err(Error::Parse(format!(
                    "face_texcoords has {} rows for {triangles} faces",
                    self.corner_texcoords.len()
                )));
            }
            let k = self.texcoords.len() as i64;
            if self.corner_texcoords.iter().flatten().any(|&i| i < -1 || i >= k) {
                return Err(Error::Parse("face_texcoords index out of range".into()));
            }
        }
        Ok(())
    }
}

/// A mesh read from or written to a file: geometry and attributes.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshFile {
    /// The geometry.
    pub mesh: Mesh,
    /// What it carries besides.
    pub attributes: Attributes,
}

/// What a reader returns before the common checks: positions, triangles and attributes.
pub(crate) struct Parsed {
    pub positions: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
    pub attributes: Attributes,
}

fn fail<T>(reason: impl Into<String>) -> Result<T> {
    Err(Error::Parse(reason.into()))
}

/// Reads a mesh and its attributes from `data` in `format`. Errors are the reason alone
/// (`file is truncated (...)`); [`read_mesh`] adds the file name.
///
/// ```
/// use holefill::io::{read_mesh_from_bytes, Format};
/// let file = read_mesh_from_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", Format::Obj).unwrap();
/// assert_eq!(file.mesh.triangles, vec![[0, 1, 2]]);
/// let err = read_mesh_from_bytes(b"v 0 0 0\nf 1 2 3\n", Format::Obj).unwrap_err();
/// assert!(!err.to_string().is_empty());
/// ```
pub fn read_mesh_from_bytes(data: &[u8], format: Format) -> Result<MeshFile> {
    if data.iter().all(|b| b.is_ascii_whitespace()) {
        return fail("file is empty");
    }
    let parsed = match format {
        Format::Obj => obj::read(data)?,
        Format::Ply => ply::read(data)?,
        Format::Stl => stl::read(data)?,
        Format::Off => off::read(data)?,
    };
    let n = parsed.positions.len();
    if parsed.triangles.is_empty() {
        return fail(format!("has no faces ({n} vertices)"));
    }
    if n > u32::MAX as usize {
        return fail(format!("has {n} vertices; at most {} are supported", u32::MAX));
    }
    if let Some((i, p)) = parsed.positions.iter().enumerate().find(|(_, p)| !p.iter().all(|c| c.is_finite())) {
        return fail(format!("vertex {i} has a non-finite coordinate ({:?}, {:?}, {:?})", p[0], p[1], p[2]));
    }
    parsed.attributes.check(n, parsed.triangles.len())?;
    Ok(MeshFile { mesh: Mesh { positions: parsed.positions, triangles: parsed.triangles }, attributes: parsed.attributes })
}

/// A path as messages show it: quoted, on one line.
fn quoted(path: &Path) -> String {
    format!("'{}'", path.to_string_lossy().replace('\r', "\\r").replace('\n', "\\n"))
}

fn file_error(action: &'static str, path: &Path, reason: impl std::fmt::Display) -> Error {
    let reason = reason.to_string();
    let reason = reason.split_whitespace().collect::<Vec<_>>().join(" ");
    Error::File { action, path: quoted(path), reason }
}

/// The one-line reason of an OS error, without Rust's " (os error N)" suffix.
fn os_reason(err: &std::io::Error) -> String {
    match err.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => {
            let text = err.to_string();
            match text.find(" (os error") {
                Some(cut) => text[..cut].to_string(),
                None => text,
            }
        }
    }
}

/// Reads the mesh file at `path`; the format comes from the extension. A file that would
/// need more memory than [`crate::limits::max_memory`] is refused before it is read in full.
///
/// ```
/// use holefill::read_mesh;
/// let err = read_mesh("no-such-scan.ply").unwrap_err();
/// assert_eq!(err.to_string(), "cannot read 'no-such-scan.ply': no such file");
/// ```
pub fn read_mesh(path: impl AsRef<Path>) -> Result<MeshFile> {
    let path = path.as_ref();
    let info = std::fs::metadata(path).map_err(|e| file_error("read", path, os_reason(&e)))?;
    if info.is_dir() {
        return Err(file_error("read", path, "is a directory, not a file"));
    }
    if !info.is_file() {
        return Err(file_error("read", path, "is not a regular file"));
    }
    let format = Format::from_path(path).map_err(|e| file_error("read", path, e))?;
    let limit = crate::limits::max_memory()?;
    crate::limits::check_file_size(info.len(), limit).map_err(|e| file_error("read", path, e))?;
    let data = std::fs::read(path).map_err(|e| file_error("read", path, os_reason(&e)))?;
    // counts the file cannot hold (a record takes a byte at least) are the reader's to
    // refuse, as truncated; counts it can hold must fit the memory
    let (vertices, faces) = announced::announced_counts(&data, format);
    if vertices.saturating_add(faces) <= data.len() as u64 {
        crate::limits::check_counts(vertices, faces, data.len() as u64, limit).map_err(|e| file_error("read", path, e))?;
    }
    read_mesh_from_bytes(&data, format).map_err(|e| file_error("read", path, e))
}

/// Encodes `file` in `format`; PLY and STL are binary unless `ascii`. Floats are written so
/// that they read back bit for bit (PLY keeps each property's type; STL stores float32, as
/// the format requires). Attributes a format cannot hold are not written (STL holds none;
/// OBJ holds colours, normals and texture coordinates; OFF colours and normals).
///
/// ```
/// use holefill::io::{read_mesh_from_bytes, write_mesh_to_bytes, Format};
/// use holefill::{Attributes, Mesh, MeshFile};
/// let mesh = Mesh::new(vec![[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.3, 0.0]], vec![[0, 1, 2]]).unwrap();
/// let file = MeshFile { mesh, attributes: Attributes::default() };
/// for format in [Format::Obj, Format::Ply, Format::Off] {
///     let bytes = write_mesh_to_bytes(&file, format, false).unwrap();
///     assert_eq!(read_mesh_from_bytes(&bytes, format).unwrap(), file, "bit for bit");
/// }
/// ```
pub fn write_mesh_to_bytes(file: &MeshFile, format: Format, ascii: bool) -> Result<Vec<u8>> {
    file.mesh.validate()?;
    file.attributes.check(file.mesh.positions.len(), file.mesh.triangles.len())?;
    if format == Format::Stl && !ascii {
        // binary STL stores float32: a larger coordinate would be written as infinity
        let beyond = file.mesh.positions.iter().enumerate().find(|(_, p)| p.iter().any(|c| c.abs() > f32::MAX as f64));
        if let Some((i, p)) = beyond {
            return fail(format!(
                "vertex {i} ({:?}, {:?}, {:?}) is beyond the float32 range of binary STL; write PLY, OBJ or ASCII STL",
                p[0], p[1], p[2]
            ));
        }
    }
    Ok(match format {
        Format::Obj => obj::write(file),
        Format::Ply => ply::write(file, ascii),
        Format::Stl => stl::write(&file.mesh, ascii),
        Format::Off => off::write(file),
    })
}

/// Writes `file` to `path` atomically: the bytes go to a temporary file next to `path`,
/// which is flushed, synced and renamed over `path`. On any error nothing is left behind
/// and an existing file at `path` is unchanged.
///
/// ```
/// use holefill::{read_mesh, write_mesh, Attributes, Mesh, MeshFile};
/// // a closed tetrahedron, through a binary PLY file and back
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
/// ).unwrap();
/// let path = std::env::temp_dir().join(format!("holefill-doc-{}.ply", std::process::id()));
/// let file = MeshFile { mesh, attributes: Attributes::default() };
/// write_mesh(&path, &file, false).unwrap();
/// let back = read_mesh(&path).unwrap();
/// std::fs::remove_file(&path).unwrap();
/// assert_eq!(back, file);
/// ```
pub fn write_mesh(path: impl AsRef<Path>, file: &MeshFile, ascii: bool) -> Result<()> {
    let path = path.as_ref();
    let format = Format::from_path(path).map_err(|e| file_error("write", path, e))?;
    let bytes = write_mesh_to_bytes(file, format, ascii).map_err(|e| file_error("write", path, e))?;
    write_atomic(path, &bytes)
}

/// Bytes written between two checks for cancellation in [`write_atomic`].
const WRITE_PIECE: usize = 8 << 20;

/// Writes `bytes` to `path` through a temporary file, synced, and a rename, then syncs the
/// directory. A cancelled call ([`crate::cancel`]) stops between pieces and leaves nothing.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if path.is_dir() {
        return Err(file_error("write", path, "is a directory"));
    }
    let directory = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if !directory.is_dir() {
        return Err(file_error("write", path, format!("directory '{}' does not exist", directory.display())));
    }
    let base: String = path.file_name().map(|n| n.to_string_lossy().chars().take(100).collect()).unwrap_or_default();
    let stamp = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
    let temporary = directory.join(format!(".{base}.{}.{stamp:x}.tmp", std::process::id()));
    let outcome = (|| -> std::io::Result<()> {
        let mut out = std::fs::OpenOptions::new().write(true).create_new(true).open(&temporary)?;
        // in pieces, so that a cancelled call (crate::cancel) stops and removes the file
        for piece in bytes.chunks(WRITE_PIECE) {
            if crate::cancel::check().is_err() {
                return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "cancelled"));
            }
            out.write_all(piece)?;
        }
        out.sync_all()?;
        if let Ok(existing) = std::fs::metadata(path) {
            std::fs::set_permissions(&temporary, existing.permissions())?;
        }
        std::fs::rename(&temporary, path)?;
        // the rename is durable once the directory is synced (where it can be opened)
        if let Ok(dir) = std::fs::File::open(&directory) {
            let _ = dir.sync_all();
        }
        Ok(())
    })();
    if let Err(err) = outcome {
        let _ = std::fs::remove_file(&temporary);
        return Err(file_error("write", path, os_reason(&err)));
    }
    Ok(())
}

/// Fan-triangulates the polygons `flat` (corners of all polygons one after another, polygon
/// `j` having `counts[j]` of them) into `triangles`; `source`, when given, gets the polygon
/// index of each triangle and `corners` the positions in `flat` of its three corners. Fan
/// triangles of polygons with more than three corners that repeat a corner are dropped. A
/// polygon with fewer than three corners is an error naming it as `what j`.
pub(crate) fn triangulate_fans(
    flat: &[u32],
    counts: &[u32],
    what: &str,
    triangles: &mut Vec<[u32; 3]>,
    mut source: Option<&mut Vec<u32>>,
    mut corners: Option<&mut Vec<[u32; 3]>>,
) -> Result<()> {
    let mut start = 0usize;
    for (j, &k) in counts.iter().enumerate() {
        let k = k as usize;
        if k < 3 {
            return fail(format!("{what} {j} has only {k} corners (a polygon needs 3)"));
        }
        for t in 0..k - 2 {
            let at = [start, start + t + 1, start + t + 2];
            let tri = at.map(|c| flat[c]);
            if k > 3 && (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
                continue;
            }
            triangles.push(tri);
            if let Some(source) = source.as_deref_mut() {
                source.push(j as u32);
            }
            if let Some(corners) = corners.as_deref_mut() {
                corners.push(at.map(|c| c as u32));
            }
        }
        start += k;
    }
    Ok(())
}

/// The rows `rows` of every property, in that order (a polygon's values for each of its
/// triangles).
pub(crate) fn gather_rows(props: Vec<Property>, rows: &[u32]) -> Vec<Property> {
    props
        .into_iter()
        .map(|p| {
            let width = p.width();
            Property { values: p.values.gather(rows, width), ..p }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fans_drop_only_repeating_fan_triangles() {
        let mut tris = Vec::new();
        let mut src = Vec::new();
        let mut corners = Vec::new();
        triangulate_fans(&[0, 1, 1, 2, 5, 5, 6], &[4, 3], "face", &mut tris, Some(&mut src), Some(&mut corners)).unwrap();
        assert_eq!(tris, vec![[0, 1, 2], [5, 5, 6]]);
        assert_eq!(src, vec![0, 1]);
        assert_eq!(corners, vec![[0, 2, 3], [4, 5, 6]]);
        assert!(triangulate_fans(&[0, 1], &[2], "face", &mut tris, None, None).is_err());
    }

    #[test]
    fn format_from_extension() {
        assert_eq!(Format::from_path(Path::new("a/B.PlY")).unwrap(), Format::Ply);
        let err = Format::from_path(Path::new("mesh.obj.gz")).unwrap_err().to_string();
        assert!(err.contains("unknown format (extension '.gz'"), "{err}");
        assert!(Format::from_path(Path::new("mesh")).unwrap_err().to_string().contains("no extension"));
    }
}
