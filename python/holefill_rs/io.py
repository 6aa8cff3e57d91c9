"""Loading and saving triangle meshes with what they carry: OBJ, PLY, STL and OFF.

Two functions make up the public face of this module:

* :func:`load_mesh` reads a file into ``(vertices, faces)``: ``float64 (n, 3)`` and
  ``int64 (m, 3)`` numpy arrays, both C-contiguous; with ``attributes=True`` also an
  :class:`~holefill_rs.attributes.Attributes` (colours, normals, texture coordinates,
  every other scalar property, with their stored types).
* :func:`save_mesh` writes ``(vertices, faces)`` and optionally their attributes to a
  file, atomically.

The parsing and encoding are done by the Rust core (``holefill::io``) without the GIL;
this module checks the arrays, builds the :class:`Attributes` and writes the bytes.

Every problem -- a missing file, an unknown extension, a truncated or malformed file,
an index out of range, a NaN coordinate, a file with points but no faces, a write that
fails -- raises :class:`holefill_rs.errors.MeshError` with a one-line message naming the
file, for example::

    cannot read 'x.ply': file is truncated (expected 1200 vertices, got 37)

A header that announces more records than the file can hold fails at once, before
anything is allocated for them.

What each format keeps
----------------------
* **OBJ, PLY, OFF** keep the vertices exactly as the file lists them: same order, same
  positions, nothing welded or dropped (unreferenced vertices stay).  Whether to merge
  vertices (for example the UV-seam copies in most OBJ files) is the caller's decision.
* **STL** stores no indices, only a soup of triangles; its corners are merged where their
  positions are *exactly* identical (bit for bit, ``-0.0`` counted equal to ``0.0``),
  numbered in order of first appearance.  No tolerance is applied.  STL has no attributes.
* **Polygons** with more than three corners (OBJ, PLY, OFF) are split by a *fan* around
  their first corner: ``(v0, v1, v2), (v0, v2, v3), ...``.  That is correct for convex
  polygons -- which quads and n-gons from modellers nearly always are -- and keeps the
  polygon's winding; a concave polygon may get overlapping triangles.  Fan triangles that
  repeat a vertex (a polygon listing a corner twice) are dropped.  Triangles keep the
  order of the polygons they come from, and face attributes repeat on each triangle of
  their polygon.
* **PLY triangle strips** (a ``tristrips`` element with a ``vertex_indices`` list, ``-1``
  restarting a strip) are decoded with alternating winding -- triangle ``i`` of a strip is
  ``(s[i], s[i+1], s[i+2])`` for even ``i`` and ``(s[i+1], s[i], s[i+2])`` for odd ``i``
  -- and degenerate strip triangles (two equal corners) are dropped; they come after the
  ``face`` triangles and get zeros for the face attributes.

Attributes (``load_mesh(path, attributes=True)``)
-------------------------------------------------
* **PLY**: every scalar ``vertex`` and ``face`` property, in its stored type:
  ``red/green/blue[/alpha]`` as ``color``, ``nx/ny/nz`` as ``normal``, ``s/t``, ``u/v`` or
  ``texture_u/texture_v`` as ``uv``, anything else (quality, confidence, intensity, ...)
  under its own name; a face ``texcoord`` list as per-corner texture coordinates.  The
  writer uses the names the file had (``source_names``) and the arrays' dtypes.
* **OBJ**: ``v x y z r g b`` colours (float, when every vertex has them), ``vt`` with their
  per-corner ``f v/vt`` indices, ``vn`` as a per-vertex ``normal`` (the normal of the
  first corner that uses the vertex; zero where none does).  Written back the same way;
  a per-vertex ``uv`` is written as ``vt`` lines, one per vertex.
* **OFF**: COFF vertex colours (integers as ``uint8``, otherwise float) and NOFF normals.
* A format that cannot hold an attribute does not write it (STL holds none, OBJ no
  scalars or face colours, OFF only vertex colours, normals and ``uv``).

Example
-------
>>> from holefill_rs.io import load_mesh, save_mesh
>>> vertices, faces = load_mesh("bunny.ply")              # doctest: +SKIP
>>> v, f, attributes = load_mesh("scan.ply", attributes=True)   # doctest: +SKIP
>>> save_mesh("scan.obj", v, f, attributes)                # doctest: +SKIP
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import numpy as np

from . import _core
from .errors import MeshError

__all__ = ["SUPPORTED_EXTENSIONS", "load_mesh", "save_mesh"]

#: The file extensions :func:`load_mesh` and :func:`save_mesh` understand (matched
#: case-insensitively).
SUPPORTED_EXTENSIONS: tuple[str, ...] = (".obj", ".ply", ".stl", ".off")

#: Property names written for a canonical key when the attributes do not name them.
_DEFAULT_NAMES = {
    "color": ("red", "green", "blue", "alpha"),
    "normal": ("nx", "ny", "nz"),
    "uv": ("s", "t"),
}

#: The dtypes the formats store, as they are; others are converted or refused.
_STORED_DTYPES = {"i1", "u1", "i2", "u2", "i4", "u4", "f4", "f8"}


# --------------------------------------------------------------------------- helpers


def _name(path) -> str:
    """The file's name quoted for a message, kept on one line."""
    try:
        text = os.fspath(path)
    except TypeError:
        return repr(path).replace("\n", "\\n")
    if isinstance(text, bytes):
        text = text.decode("utf-8", "replace")
    return "'" + text.replace("\r", "\\r").replace("\n", "\\n") + "'"


def _one_line(text) -> str:
    """Collapse any message to one line."""
    return " ".join(str(text).split()) or "unknown error"


def _error(action: str, path, why) -> MeshError:
    return MeshError(f"cannot {action} {_name(path)}: {_one_line(why)}")


def _checked(vertices, faces, path, action: str = "write"):
    """Validate a mesh and return it as ``(float64 (n,3), int64 (m,3))`` C arrays.

    The arrays given to :func:`save_mesh` are checked here (the readers check files in
    the Rust core, with the same messages).  Raises :class:`MeshError` ("cannot <action> '<path>': ...") when the mesh has no
    faces, a coordinate is NaN or infinite, or a face index is negative or not smaller
    than the number of vertices.
    """
    try:
        v = np.asarray(vertices)
        f = np.asarray(faces)
    except Exception as exc:  # e.g. ragged nested lists
        raise _error(action, path, f"vertices and faces must be arrays ({exc})") from None
    if v.ndim != 2 or v.shape[1] != 3:
        raise _error(action, path, f"vertices must have shape (n, 3), not {v.shape}")
    if v.dtype.kind not in "iuf":
        raise _error(action, path, f"vertices must be numbers, not {v.dtype}")
    n = len(v)
    if f.size == 0:
        raise _error(action, path, f"has no faces ({n} vertices)")
    if f.ndim != 2 or f.shape[1] != 3:
        raise _error(action, path, f"faces must have shape (m, 3), not {f.shape}")
    if f.dtype.kind == "f":
        if not np.all(np.isfinite(f)) or not np.all(f == np.round(f)):
            raise _error(action, path, "face indices must be integers")
        if np.abs(f).max() >= 2.0**62:
            raise _error(action, path, f"face index {float(np.abs(f).max()):g} is out of range")
    elif f.dtype.kind not in "iu":
        raise _error(action, path, f"face indices must be integers, not {f.dtype}")
    v = np.ascontiguousarray(v, dtype=np.float64)
    if f.dtype.kind == "u" and f.dtype.itemsize == 8 and f.max() > np.iinfo(np.int64).max:
        raise _error(action, path, f"face index {int(f.max())} is out of range")
    f = np.ascontiguousarray(f, dtype=np.int64)
    finite = np.isfinite(v)
    if not finite.all():
        row = int(np.nonzero(~finite.all(axis=1))[0][0])
        raise _error(
            action, path, f"vertex {row} has a non-finite coordinate {tuple(v[row].tolist())}"
        )
    lo, hi = int(f.min()), int(f.max())
    if lo < 0:
        row = int(np.nonzero((f < 0).any(axis=1))[0][0])
        raise _error(action, path, f"face {row} has a negative vertex index {f[row].tolist()}")
    if hi >= n:
        row = int(np.nonzero((f >= n).any(axis=1))[0][0])
        raise _error(
            action,
            path,
            f"face {row} uses vertex index {int(f[row].max())}, "
            f"but there are only {n} vertices (indices are 0-based)",
        )
    return v, f


def _extension(path) -> str:
    name = os.fspath(path)
    if isinstance(name, bytes):
        name = name.decode("utf-8", "replace")
    return os.path.splitext(name)[1].lower()


def _unknown_format(ext: str) -> str:
    shown = f"extension {ext!r}" if ext else "no extension"
    return f"unknown format ({shown}; supported: {', '.join(SUPPORTED_EXTENSIONS)})"


def _to_attributes(vertex_props, face_props, texcoords, face_texcoords):
    """An :class:`Attributes` from the core's ``(key, names, array)`` lists."""
    from .attributes import Attributes

    result = Attributes(texcoords=texcoords, face_texcoords=face_texcoords)
    for key, names, values in vertex_props:
        result.vertex[key] = values
        result.source_names[key] = tuple(names)
    for key, names, values in face_props:
        result.face[key] = values
        result.source_names["face:" + key] = tuple(names)
    return result


def load_mesh(path, attributes: bool = False):
    """Read a triangle mesh from an OBJ, PLY, STL or OFF file.

    The format is chosen by the file extension, case-insensitively (see
    :data:`SUPPORTED_EXTENSIONS`).  PLY may be ``ascii``, ``binary_little_endian`` or
    ``binary_big_endian`` and may store its faces as a ``face`` list, a ``tristrips``
    list (``-1`` restarts a strip) or both; STL may be ASCII or binary.

    Vertices of OBJ, PLY and OFF files are returned exactly as stored, in file order,
    never merged; STL corners with exactly identical positions are merged (STL has no
    indices).  Polygons with more than three corners are fan-triangulated around their
    first corner (correct for convex polygons).  See the module documentation.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read.
    attributes : bool
        Also return the file's colours, normals, texture coordinates and other properties.

    Returns
    -------
    vertices : numpy.ndarray
        ``float64`` array of shape ``(n, 3)``, C-contiguous, all finite.
    faces : numpy.ndarray
        ``int64`` array of shape ``(m, 3)``, C-contiguous, ``m >= 1``, every index in
        ``0 .. n-1``.
    attributes : Attributes
        Only with ``attributes=True``: what the file carries (empty when nothing).

    Raises
    ------
    MeshError
        For every problem: missing file, directory, unknown extension, empty file,
        data that is not of the format, truncated file, index out of range, negative
        index, non-finite coordinate, no faces.  The message is one line and names the
        file.

    Example
    -------
    >>> vertices, faces = load_mesh("spot.obj")                # doctest: +SKIP
    >>> vertices.shape, faces.shape                            # doctest: +SKIP
    ((2930, 3), (5856, 3))
    """
    try:
        name = os.fspath(path)
    except TypeError:
        raise _error("read", path, f"not a file path ({type(path).__name__})") from None
    if isinstance(name, bytes):
        name = os.fsdecode(name)
    try:
        vertices, faces, vertex_props, face_props, texcoords, face_texcoords = _core.read_mesh(name)
    except UnicodeEncodeError:
        raise _error("read", path, "the path cannot be encoded") from None
    if not attributes:
        return vertices, faces
    return vertices, faces, _to_attributes(vertex_props, face_props, texcoords, face_texcoords)


def _stored(values, what: str, path) -> np.ndarray:
    """``values`` as a C-contiguous array of a dtype the formats store (bool as uint8,
    64-bit integers as 32-bit ones when they fit, float16 as float32)."""
    array = np.asarray(values)
    if array.ndim not in (1, 2):
        raise _error("write", path, f"{what} must be a 1- or 2-dimensional array, not {array.shape}")
    code = array.dtype.str[1:]
    if array.dtype.kind == "b":
        array = array.astype(np.uint8)
    elif array.dtype.kind in "iu" and code not in _STORED_DTYPES:
        target = np.uint32 if array.dtype.kind == "u" else np.int32
        limits = np.iinfo(target)
        if array.size and (array.min() < limits.min or array.max() > limits.max):
            raise _error("write", path, f"{what} has values outside the 32-bit range the formats store")
        array = array.astype(target)
    elif array.dtype.kind == "f" and code not in _STORED_DTYPES:
        array = array.astype(np.float32 if array.dtype.itemsize < 4 else np.float64)
    elif code not in _STORED_DTYPES:
        raise _error("write", path, f"{what} has dtype {array.dtype}, which no mesh format stores")
    return np.ascontiguousarray(array.astype(array.dtype.newbyteorder("=")))


def _attribute_tuples(attributes, n: int, m: int, path):
    """The core's ``(key, names, array)`` lists and corner arrays for ``attributes``."""
    if attributes is None:
        return [], [], None, None
    try:
        attributes.check(n, m)
    except MeshError as exc:
        raise _error("write", path, exc) from None
    out = []
    for prefix, table in (("", attributes.vertex), ("face:", attributes.face)):
        tuples = []
        for key, values in table.items():
            array = _stored(values, f"{'face' if prefix else 'vertex'} attribute {key!r}", path)
            width = 1 if array.ndim == 1 else array.shape[1]
            names = tuple(attributes.source_names.get(prefix + key, ()))
            if len(names) != width:
                default = _DEFAULT_NAMES.get(key, ())
                names = default[:width] if len(default) >= width else (
                    (key,) if width == 1 else tuple(f"{key}_{i}" for i in range(width))
                )
            tuples.append((key, list(names), array))
        out.append(tuples)
    texcoords = face_texcoords = None
    if attributes.texcoords is not None:
        texcoords = np.ascontiguousarray(attributes.texcoords, dtype=np.float64)
        face_texcoords = np.ascontiguousarray(attributes.face_texcoords, dtype=np.int64)
        if texcoords.ndim != 2 or texcoords.shape[1] != 2:
            raise _error("write", path, f"texcoords must have shape (k, 2), not {texcoords.shape}")
    return out[0], out[1], texcoords, face_texcoords


def save_mesh(path, vertices, faces=None, attributes=None, *, ascii: bool = False, durable: bool = True) -> None:
    """Write a triangle mesh (and what it carries) to an OBJ, PLY, STL or OFF file, atomically.

    The format is chosen by the extension, case-insensitively.  PLY is written as
    ``binary_little_endian`` with ``double`` coordinates and STL as binary (float32, as
    the format requires) unless ``ascii=True``; OBJ and OFF are text.  Floats are
    written so that OBJ, OFF and PLY read back bit for bit with :func:`load_mesh`.

    The data go to a temporary file in the destination's directory, which is flushed,
    ``fsync``-ed and then renamed over ``path`` with :func:`os.replace`.  If anything
    fails, the temporary file is removed, no output file is created and an existing file
    at ``path`` is left untouched.  ``durable=False`` leaves out the two ``fsync`` calls
    (of the file and of its directory): the write stays atomic for every reader and
    against a crash of this process, but a power loss may lose it; for callers that
    make many files durable at once (:func:`holefill_rs.batch.run` does, once per batch).

    Parameters
    ----------
    path : str or os.PathLike
        Destination; its extension picks the format.
    vertices : array_like or trimesh.Trimesh
        ``(n, 3)`` finite coordinates, or a ``trimesh.Trimesh`` (then leave ``faces``
        out).
    faces : array_like
        ``(m, 3)`` integer vertex indices, ``0 <= index < n``, ``m >= 1``.
    attributes : Attributes, optional
        Colours, normals, texture coordinates and other properties to write where the
        format holds them (PLY keeps names and dtypes; see the module documentation).
    ascii : bool
        Write PLY or STL as text instead of binary (ignored for OBJ and OFF).
    durable : bool
        ``fsync`` the file and its directory before returning (the default).

    Raises
    ------
    MeshError
        Unknown extension, invalid mesh (shape, NaN/inf, index range, no faces), an
        attribute that does not match the mesh, a missing destination directory, or any
        OS error while writing.  One line naming the file.

    Example
    -------
    >>> save_mesh("out.ply", vertices, faces)                 # doctest: +SKIP
    >>> save_mesh("out.stl", vertices, faces, ascii=True)     # doctest: +SKIP
    """
    if faces is None and hasattr(vertices, "vertices") and hasattr(vertices, "faces"):
        vertices, faces = vertices.vertices, vertices.faces
    if faces is None:
        raise _error("write", path, "no faces given")
    try:
        os.fspath(path)
    except TypeError:
        raise _error("write", path, f"not a file path ({type(path).__name__})") from None
    ext = _extension(path)
    if ext not in SUPPORTED_EXTENSIONS:
        raise _error("write", path, _unknown_format(ext))
    v, f = _checked(vertices, faces, path, action="write")
    vertex_props, face_props, texcoords, face_texcoords = _attribute_tuples(attributes, len(v), len(f), path)
    try:
        target = os.fspath(path)
        directory = os.path.dirname(os.path.abspath(target))
    except (TypeError, ValueError) as exc:
        raise _error("write", path, exc) from None
    if not os.path.isdir(directory):
        raise _error("write", path, f"directory '{directory}' does not exist")
    if os.path.isdir(target):
        raise _error("write", path, "is a directory")
    try:
        payload = _core.encode_mesh(ext, v, f, vertex_props, face_props, texcoords, face_texcoords, ascii)
    except MeshError as exc:
        raise _error("write", path, exc) from None
    except MemoryError:
        raise _error("write", path, "not enough memory") from None
    _write_atomic(target, directory, payload, path, durable)


def write_bytes_atomic(path, payload: bytes, *, durable: bool = True) -> None:
    """Write ``payload`` to ``path`` atomically, as :func:`save_mesh` does (reports,
    pictures; ``durable`` as there); raises a one-line :class:`MeshError` naming the file
    on failure."""
    target = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(target))
    if not os.path.isdir(directory):
        raise _error("write", path, f"directory '{directory}' does not exist")
    if os.path.isdir(target):
        raise _error("write", path, "is a directory")
    _write_atomic(target, directory, payload, path, durable)


def write_json(path, data: dict) -> None:
    """Write ``data`` as indented JSON to ``path`` atomically (the commands' reports)."""
    write_bytes_atomic(path, (json.dumps(data, indent=2) + "\n").encode("utf-8"))


def check_output_path(path) -> None:
    """Refuse, before any work, an output path whose extension no writer knows or whose
    directory does not exist (one-line :class:`MeshError`)."""
    ext = Path(path).suffix.lower()
    if ext not in SUPPORTED_EXTENSIONS:
        raise MeshError(
            f"cannot write '{path}': unknown extension '{ext or '(none)'}' "
            f"(supported: {', '.join(SUPPORTED_EXTENSIONS)})"
        )
    parent = Path(path).resolve().parent
    if not parent.is_dir():
        raise MeshError(f"cannot write '{path}': directory '{parent}' does not exist")


def _write_atomic(target: str, directory: str, payload: bytes, path, durable: bool = True) -> None:
    """Write ``payload`` to a temporary file next to ``target``, fsync, rename (and fsync
    the directory); without the fsyncs when ``durable`` is false.

    The temporary file is created with mode 0o666 (less the umask) or, when ``target``
    exists, gets that file's permissions, so that the result looks like a plain write.
    """
    tmp = None
    try:
        base = os.path.basename(target)[:100]
        flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
        for _ in range(100):
            name = os.path.join(directory, f".{base}.{os.urandom(6).hex()}.tmp")
            try:
                fd = os.open(name, flags, 0o666)
            except FileExistsError:
                continue
            tmp = name
            break
        else:  # pragma: no cover - 100 collisions of 48 random bits
            raise OSError("cannot create a temporary file")
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
            handle.flush()
            if durable:
                os.fsync(handle.fileno())
        try:
            os.chmod(tmp, stat.S_IMODE(os.stat(target).st_mode))
        except FileNotFoundError:
            pass
        os.replace(tmp, target)
        tmp = None
        if not durable:
            return
        try:  # make the rename itself durable; not possible everywhere
            dir_fd = os.open(directory, os.O_RDONLY)
        except OSError:
            return
        try:
            os.fsync(dir_fd)
        except OSError:
            pass
        finally:
            os.close(dir_fd)
    except OSError as exc:
        raise _error("write", path, exc.strerror or exc) from None
    except Exception as exc:
        raise _error("write", path, f"{type(exc).__name__}: {exc}") from None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
