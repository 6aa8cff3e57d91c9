"""Point-cloud files: PLY (ASCII or binary; the ``vertex`` element's x, y, z), XYZ text
(three numbers per line), and the vertices of OBJ/OFF/STL meshes. Written as binary PLY,
atomically (temporary file, then rename)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from ..errors import MeshError

_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
              "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
              "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}


def _read_ply(path: Path) -> np.ndarray:
    data = path.read_bytes()
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise MeshError(f"cannot read '{path}': not a PLY file")
    body_start = data.index(b"\n", end) + 1
    header = data[:end].decode("ascii", "replace").splitlines()
    fmt, elements = None, []
    for line in header:
        words = line.split()
        if not words:
            continue
        if words[0] == "format":
            fmt = words[1]
        elif words[0] == "element":
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property" and elements:
            if words[1] == "list":
                elements[-1][2].append((words[4], None))
            elif words[1] in _PLY_TYPES:
                elements[-1][2].append((words[2], _PLY_TYPES[words[1]]))
            else:
                raise MeshError(f"cannot read '{path}': unknown PLY type '{words[1]}'")
    if not elements or elements[0][0] != "vertex":
        raise MeshError(f"cannot read '{path}': the first PLY element must be 'vertex'")
    _, count, props = elements[0]
    names = [n for n, _ in props]
    if not {"x", "y", "z"} <= set(names) or any(t is None for _, t in props):
        raise MeshError(f"cannot read '{path}': the vertex element needs x, y, z and no list properties")
    if fmt == "ascii":
        rows = data[body_start:].decode("ascii", "replace").splitlines()[:count]
        try:
            table = np.array([r.split()[: len(names)] for r in rows], dtype=float).reshape(-1, len(names))
        except ValueError:
            raise MeshError(f"cannot read '{path}': a vertex row is not numbers") from None
        if len(table) != count:
            raise MeshError(f"cannot read '{path}': {len(table)} of {count} vertices present")
        return table[:, [names.index(a) for a in "xyz"]]
    order = {"binary_little_endian": "<", "binary_big_endian": ">"}.get(fmt)
    if order is None:
        raise MeshError(f"cannot read '{path}': unknown PLY format '{fmt}'")
    dtype = np.dtype([(n, order + t) for n, t in props])
    if len(data) - body_start < dtype.itemsize * count:
        raise MeshError(f"cannot read '{path}': the file ends inside the vertex data")
    table = np.frombuffer(data, dtype=dtype, count=count, offset=body_start)
    return np.stack([table[a].astype(np.float64) for a in "xyz"], 1)


def load_points(path) -> np.ndarray:
    """The points ``float64 (n, 3)`` of a point-cloud file (see the module documentation)."""
    path = Path(path)
    if not path.is_file():
        raise MeshError(f"cannot read '{path}': no such file")
    suffix = path.suffix.lower()
    if suffix == ".ply":
        points = _read_ply(path)
    elif suffix in (".xyz", ".txt"):
        try:
            points = np.loadtxt(path, usecols=(0, 1, 2), ndmin=2, comments="#")
        except ValueError:
            raise MeshError(f"cannot read '{path}': expected three numbers per line") from None
    else:
        from ..io import load_mesh

        points = load_mesh(path)[0]
    if not np.isfinite(points).all():
        raise MeshError(f"cannot read '{path}': a point has a non-finite coordinate")
    return np.ascontiguousarray(points, dtype=np.float64)


def save_points(path, points) -> None:
    """Writes ``points`` ``(n, 3)`` as a binary little-endian PLY with double coordinates,
    atomically."""
    path = Path(path)
    points = np.ascontiguousarray(points, dtype="<f8")
    header = (f"ply\nformat binary_little_endian 1.0\ncomment holefill\nelement vertex {len(points)}\n"
              "property double x\nproperty double y\nproperty double z\nend_header\n").encode()
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", prefix=f".{path.name}.")
    except OSError as exc:
        raise MeshError(f"cannot write '{path}': {exc.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(header + points.tobytes())
        os.replace(tmp, path)
    except OSError as exc:
        os.unlink(tmp)
        raise MeshError(f"cannot write '{path}': {exc.strerror}") from None
