"""Many files at once: ``holefill batch`` and :func:`run`.

Inputs are files, folders (searched recursively for every supported extension) and glob
patterns; each output keeps its input's path relative to the folder (or the glob's fixed
prefix, or a file's own folder) under ``out_dir`` and gets a JSON report next to it
(``NAME.EXT.json``: the operation, its options, the input's SHA-256 and the op's report).

The files run in a local pool of worker processes (default one per core, each running the
Rust core on one thread, biggest files first) or, with a ``dask.distributed.Client``, one
task per file on a Dask cluster. A file that is broken, exceeds the timeout or kills its
worker (crash, out of memory) becomes a failed row; the batch goes on. Outputs and reports
are written atomically, so an interrupted batch leaves only whole files, and ``resume``
skips files whose output and report exist and whose input hash matches the report.

The summary is ``batch.json``, ``batch.csv`` and a self-contained ``index.html`` (sortable
table, a before/after thumbnail per file drawn by :func:`holefill_rs.demo.render_before_after`).
"""

from __future__ import annotations

import asyncio
import base64
import csv
import glob
import hashlib
import html
import io as _stdio
import json
import os
import signal
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence

from .errors import MeshError

# Where the OS can flush every file at once (os.sync), a batch writes its files without an
# fsync each and flushes them once at its end; elsewhere each write is fsync-ed.
_CAN_SYNC = hasattr(os, "sync")
OPS = ("fill", "clean", "repair")
SUMMARY_FIELDS = ("file", "status", "holes_found", "holes_filled", "holes_left_open", "faces_before",
                  "faces_after", "seconds", "error", "output", "input_via")
THUMBNAILS_DIR = "batch_thumbnails"
_THUMBNAIL_SIZE = dict(width=336, height=154)


@dataclass
class Task:
    """One input file of a batch and where its results go."""

    path: str
    rel: str
    output: str
    report: str
    thumbnail: str
    size: int


def _has_glob(text: str) -> bool:
    return any(c in text for c in "*?[")


def _glob_root(pattern: str) -> Path:
    parts = Path(pattern).parts
    fixed = []
    for part in parts:
        if _has_glob(part):
            break
        fixed.append(part)
    return Path(*fixed) if fixed else Path(".")


def collect_inputs(inputs: Sequence[str]) -> List[tuple]:
    """``(path, relative path)`` of every mesh file that ``inputs`` (files, folders, globs)
    name, in the order given; raises :class:`MeshError` for a name that matches nothing."""
    from .io import SUPPORTED_EXTENSIONS

    found = []
    for item in map(str, inputs):
        if _has_glob(item) and not os.path.exists(item):
            root = _glob_root(item)
            matches = sorted(p for p in glob.glob(item, recursive=True) if os.path.isfile(p))
            if not matches:
                raise MeshError(f"no file matches '{item}'")
            found += [(os.path.abspath(p), os.path.relpath(p, root)) for p in matches]
        elif os.path.isdir(item):
            matches = sorted(p for p in Path(item).rglob("*")
                             if p.is_file() and p.suffix.lower() in SUPPORTED_EXTENSIONS)
            if not matches:
                raise MeshError(f"no mesh file ({', '.join(SUPPORTED_EXTENSIONS)}) in folder '{item}'")
            found += [(os.path.abspath(p), os.path.relpath(p, item)) for p in matches]
        elif os.path.exists(item):
            found.append((os.path.abspath(item), os.path.basename(item)))
        else:
            raise MeshError(f"cannot read '{item}': no such file or folder")
    return found


def plan(inputs: Sequence[str], out_dir: str) -> List[Task]:
    """The tasks of a batch, biggest input first; refuses two inputs with one output."""
    tasks, seen = [], {}
    out = Path(out_dir).resolve()
    for path, rel in collect_inputs(inputs):
        if path in seen.values():
            continue
        if rel in seen:
            raise MeshError(f"'{seen[rel]}' and '{path}' would both be written to '{out / rel}'")
        seen[rel] = path
        try:
            size = os.path.getsize(path)
        except OSError:
            size = 0
        tasks.append(Task(path=path, rel=rel, output=str(out / rel), report=str(out / rel) + ".json",
                          thumbnail=str(out / THUMBNAILS_DIR / rel) + ".png", size=size))
    tasks.sort(key=lambda t: -t.size)
    return tasks


def file_sha256(path: str) -> str:
    """Hex SHA-256 of the file at ``path``."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _row(task: Task, status: str, **values) -> dict:
    row = {k: None for k in SUMMARY_FIELDS}
    row.update(file=task.path, status=status, output=task.output if status != "failed" else None)
    row.update(values)
    return row


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    text = text[0] if text else ""
    return text if isinstance(exc, MeshError) else f"{type(exc).__name__}: {text}"


def _apply(op: str, mesh, options: dict):
    """Runs ``op`` on ``mesh`` (``(vertices, faces, attributes)``): ``(result, report dict,
    holes found, filled, left open)``, the result in the same form."""
    from . import api

    if op == "fill":
        result, report = api.fill_holes(mesh, threads=1, **options)
        return result, report.to_dict(), len(report.holes), report.filled, report.left_open
    if op == "clean":
        result, report = api.clean(mesh, **options)
        holes = len(api.detect_holes(result[:2]))
        return result, report.to_dict(), holes, 0, holes
    result, report = api.repair(mesh, threads=1, **options)
    left = len(api.detect_holes(result[:2]))
    return result, report.to_dict(), report.holes_filled + report.holes_left, report.holes_filled, left


def before_after_thumbnail(before, after, holes_before, first_new_face: Optional[int]) -> bytes:
    """PNG of the before/after picture: the faces around the holes, then the new faces (from
    ``first_new_face`` on, for ``fill``) or those around the holes left (else), in red."""
    import numpy as np

    from . import api
    from .demo import faces_touching
    from .thumbnail import before_after_png

    v0, f0 = before
    v1, f1 = after[0], after[1]
    mark0 = faces_touching(f0, holes_before.holes) if len(holes_before) else np.zeros(len(f0), bool)
    if first_new_face is not None:
        mark1 = np.arange(len(f1)) >= first_new_face
    else:
        holes_after = api.detect_holes((v1, f1))
        mark1 = faces_touching(f1, holes_after.holes) if len(holes_after) else np.zeros(len(f1), bool)
    return before_after_png((v0, f0), (v1, f1), mark0, mark1, **_THUMBNAIL_SIZE)


def process_file(load_path: str, op: str, options: dict, thumbnail: bool = True) -> dict:
    """Runs ``op`` on the file at ``load_path``: ``{"mesh", "report", "stats", "thumbnail",
    "sha256"}``; raises :class:`MeshError` (or anything) when the file cannot be done."""
    from . import api
    from . import io as mesh_io

    sha = file_sha256(load_path)
    start = time.perf_counter()
    vertices, faces, attributes = mesh_io.load_mesh(load_path, attributes=True)
    result, report, found, filled, left = _apply(op, (vertices, faces, attributes), options)
    seconds = time.perf_counter() - start
    picture = None
    if thumbnail:
        try:
            first_new_face = report["input_faces"] if op == "fill" else None
            picture = before_after_thumbnail((vertices, faces), result, api.detect_holes((vertices, faces)), first_new_face)
        except ImportError:
            picture = None
    stats = dict(holes_found=found, holes_filled=filled, holes_left_open=left, faces_before=int(len(faces)),
                 faces_after=int(len(result[1])), seconds=round(seconds, 4))
    return {"mesh": tuple(result), "report": report, "stats": stats, "thumbnail": picture, "sha256": sha}


def _report_bytes(task: Task, op: str, options: dict, done: dict, row: dict, output_sha256: str) -> bytes:
    data = {"input": task.path, "input_sha256": done["sha256"], "output": task.output,
            "output_sha256": output_sha256, "op": op, "options": options, "batch_row": row, op: done["report"]}
    return (json.dumps(data, indent=2, default=str) + "\n").encode("utf-8")


def _write_results(task: Task, op: str, options: dict, done: dict, mesh_bytes: Optional[bytes] = None,
                   input_via: str = "path") -> dict:
    """Writes the mesh (``mesh_bytes`` as they are, else encoded here), the thumbnail and
    then the report with the output's hash, each atomically; returns the file's row.

    The writes are not ``fsync``-ed one by one (two fsyncs per file cost more than a small
    file's fill); :func:`run` makes the whole batch durable at its end, and ``--resume``
    checks each output against the hash in its report, so a file lost to a power cut
    before that is done again."""
    from .io import save_mesh, write_bytes_atomic

    os.makedirs(os.path.dirname(task.output), exist_ok=True)
    row = _row(task, "ok", input_via=input_via, **done["stats"])
    durable = not _CAN_SYNC
    try:
        if mesh_bytes is None:
            vertices, faces, attributes = done["mesh"]
            save_mesh(task.output, vertices, faces, attributes=attributes, durable=durable)
            output_sha256 = file_sha256(task.output)
        else:
            write_bytes_atomic(task.output, mesh_bytes, durable=durable)
            output_sha256 = hashlib.sha256(mesh_bytes).hexdigest()
        if done["thumbnail"] is not None:
            os.makedirs(os.path.dirname(task.thumbnail), exist_ok=True)
            write_bytes_atomic(task.thumbnail, done["thumbnail"], durable=durable)
        write_bytes_atomic(task.report, _report_bytes(task, op, options, done, row, output_sha256), durable=durable)
    except BaseException:
        _remove_outputs(task)
        raise
    return row


def _remove_outputs(task: Task) -> None:
    """Removes what a task may have left: its outputs and their temporary files."""
    for target in (task.output, task.report, task.thumbnail):
        directory, base = os.path.split(target)
        for leftover in [target] + glob.glob(os.path.join(glob.escape(directory), f".{glob.escape(base[:100])}.*.tmp")):
            try:
                os.unlink(leftover)
            except OSError:
                pass


def run_task(task: Task, op: str, options: dict, thumbnails: bool = True) -> dict:
    """Does one file of a local batch (inside a worker): its row, failed with the reason
    when the file cannot be done."""
    try:
        done = process_file(task.path, op, options, thumbnails)
        return _write_results(task, op, options, done)
    except Exception as exc:  # noqa: BLE001 - every failure of one file is that file's row
        _remove_outputs(task)
        return _row(task, "failed", error=_one_line(exc), input_via="path")


def resumable_row(task: Task, op: str, options: dict) -> Optional[dict]:
    """The stored row of a file done before with the same op and options, if its output and
    report exist and the hashes of the input and of the output match the report's; else
    ``None``."""
    if not (os.path.isfile(task.output) and os.path.isfile(task.report)):
        return None
    try:
        data = json.loads(Path(task.report).read_text(encoding="utf-8"))
        if data.get("op") != op or data.get("options") != json.loads(json.dumps(options, default=str)):
            return None
        if data.get("input_sha256") != file_sha256(task.path):
            return None
        if data.get("output_sha256") != file_sha256(task.output):
            return None
        row = dict(data["batch_row"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    row["status"] = "skipped"
    return row


# ----------------------------------------------------------------------- local pool


def _worker_main(conn, op: str, options: dict, thumbnails: bool) -> None:
    """A pool worker: receives tasks, sends rows, until the pipe closes. Ctrl-C is left to
    the parent, which stops the workers itself."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        conn.send("started")
        conn.send(run_task(task, op, options, thumbnails))


def _death_reason(exitcode: Optional[int]) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        hint = " (out of memory?)" if name == "SIGKILL" else ""
        return f"the worker died: killed by {name}{hint}"
    return f"the worker died: exit status {exitcode}"


class _Slot:
    def __init__(self, ctx, op, options, thumbnails):
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_worker_main, args=(child, op, options, thumbnails), daemon=True)
        self.process.start()
        child.close()
        self.task: Optional[Task] = None
        self.started: Optional[float] = None  # when the worker took the task (the timeout counts from there)

    def stop(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(5)
        self.conn.close()


def _run_local(tasks: List[Task], op: str, options: dict, workers: int, timeout: Optional[float],
               thumbnails: bool, on_row: Callable[[dict], None]) -> None:
    import multiprocessing
    from multiprocessing.connection import wait

    ctx = multiprocessing.get_context("spawn")
    pending = list(reversed(tasks))
    slots = [_Slot(ctx, op, options, thumbnails) for _ in range(max(1, min(workers, len(tasks))))]
    try:
        while pending or any(s.task for s in slots):
            for slot in slots:
                if slot.task is None and pending:
                    slot.task, slot.started = pending.pop(), None
                    slot.conn.send(slot.task)
            busy = [s for s in slots if s.task]
            running = [s.started + timeout for s in busy if s.started is not None and timeout is not None]
            wait_for = max(0.01, min(running) - time.monotonic()) if running else 0.5
            wait([s.conn for s in busy] + [s.process.sentinel for s in busy], timeout=min(wait_for, 0.5))
            for i, slot in enumerate(slots):
                if slot.task is None:
                    continue
                row = None
                try:
                    while row is None and slot.conn.poll():
                        message = slot.conn.recv()
                        if message == "started":
                            slot.started = time.monotonic()
                        else:
                            row = message
                except (EOFError, OSError):
                    pass
                if row is None:
                    elapsed = 0.0 if slot.started is None else time.monotonic() - slot.started
                    if slot.process.is_alive() and (timeout is None or elapsed < timeout):
                        continue
                    reason = (_death_reason(slot.process.exitcode) if not slot.process.is_alive()
                              else f"timed out after {timeout:g} s")
                    slot.stop()
                    _remove_outputs(slot.task)
                    row = _row(slot.task, "failed", error=reason, input_via="path", seconds=round(elapsed, 4))
                    slots[i] = _Slot(ctx, op, options, thumbnails)
                slot.task = None
                on_row(row)
    finally:
        for slot in slots:
            if slot.task is not None:
                slot.stop()
                _remove_outputs(slot.task)
            else:
                try:
                    slot.conn.send(None)
                except OSError:
                    pass
                slot.process.join(2)
                slot.stop()


# ----------------------------------------------------------------------------- Dask


def dask_task(path: str, sha256: str, data: Optional[bytes], op: str, options: dict, thumbnails: bool) -> dict:
    """One file on a Dask worker: reads ``path`` when the worker sees the same file there
    (same SHA-256), else works on ``data`` (the file's bytes; ``{"need_bytes": True}`` when
    they were not sent). Returns the encoded mesh, the results and how the input came."""
    from .io import save_mesh

    with tempfile.TemporaryDirectory(prefix="holefill-batch-") as tmp:
        via = "path"
        if data is None:
            try:
                if file_sha256(path) != sha256:
                    return {"need_bytes": True}
            except OSError:
                return {"need_bytes": True}
            load_path = path
        else:
            via = "bytes"
            load_path = os.path.join(tmp, "input" + Path(path).suffix.lower())
            Path(load_path).write_bytes(data)
        try:
            done = process_file(load_path, op, options, thumbnails)
        except Exception as exc:  # noqa: BLE001 - the file's failed row
            return {"error": _one_line(exc), "via": via}
        out = os.path.join(tmp, "output" + Path(path).suffix.lower())
        vertices, faces, attributes = done.pop("mesh")
        save_mesh(out, vertices, faces, attributes=attributes)
        return {"done": done, "mesh_bytes": Path(out).read_bytes(), "via": via}


def _run_dask(tasks: List[Task], op: str, options: dict, client, timeout: Optional[float], thumbnails: bool,
              on_row: Callable[[dict], None]) -> None:
    from dask.distributed import wait

    by_key: Dict[str, tuple] = {}

    def submit(task: Task, sha: str, data: Optional[bytes]) -> None:
        future = client.submit(dask_task, task.path, sha, data, op, options, thumbnails, pure=False,
                               priority=task.size)
        by_key[future.key] = (future, task, sha)

    for task in tasks:
        try:
            submit(task, file_sha256(task.path), None)
        except OSError as exc:
            on_row(_row(task, "failed", error=f"cannot read '{task.path}': {exc.strerror or exc}"))
    first_seen: Dict[str, float] = {}
    try:
        while by_key:
            futures = [f for f, _, _ in by_key.values()]
            try:
                finished = wait(futures, timeout=0.5, return_when="FIRST_COMPLETED").done
            except (TimeoutError, asyncio.TimeoutError):
                finished = set()
            now = time.monotonic()
            if timeout is not None:
                for keys in client.processing().values():
                    for key in keys:
                        first_seen.setdefault(key, now)
            for key, (future, task, sha) in list(by_key.items()):
                if future not in finished:
                    if timeout is not None and key in first_seen and now - first_seen[key] > timeout:
                        del by_key[key]
                        future.cancel()
                        on_row(_row(task, "failed", error=f"timed out after {timeout:g} s", seconds=timeout))
                    continue
                del by_key[key]
                try:
                    result = future.result()
                except Exception as exc:  # noqa: BLE001 - a worker died with the task (KilledWorker) or it raised
                    on_row(_row(task, "failed", error=f"the task failed on the cluster: {_one_line(exc)}"))
                    continue
                if result.get("need_bytes"):
                    submit(task, sha, Path(task.path).read_bytes())
                elif "error" in result:
                    on_row(_row(task, "failed", error=result["error"], input_via=result["via"]))
                else:
                    try:
                        on_row(_write_results(task, op, options, result["done"], result["mesh_bytes"], result["via"]))
                    except MeshError as exc:
                        on_row(_row(task, "failed", error=str(exc), input_via=result["via"]))
    finally:
        for future, _, _ in by_key.values():
            future.cancel()


# -------------------------------------------------------------------------- summary


def write_summary(out_dir: str, rows: List[dict], tasks: List[Task]) -> None:
    """Writes ``batch.json``, ``batch.csv`` and ``index.html`` into ``out_dir`` atomically."""
    from .io import write_bytes_atomic

    out = Path(out_dir)
    failed = sum(r["status"] == "failed" for r in rows)
    data = {"files": len(rows), "ok": sum(r["status"] == "ok" for r in rows),
            "skipped": sum(r["status"] == "skipped" for r in rows), "failed": failed, "rows": rows}
    write_bytes_atomic(out / "batch.json", (json.dumps(data, indent=2) + "\n").encode("utf-8"))
    text = _stdio.StringIO()
    writer = csv.DictWriter(text, fieldnames=SUMMARY_FIELDS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_bytes_atomic(out / "batch.csv", text.getvalue().encode("utf-8"))
    thumbnails = {t.path: t.thumbnail for t in tasks}
    write_bytes_atomic(out / "index.html", html_report(rows, thumbnails).encode("utf-8"))


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>holefill batch</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; }}
table {{ border-collapse: collapse; }}
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: middle; }}
th {{ cursor: pointer; background: #f0f0f0; }}
tr.failed td {{ background: #fde8e8; }}
td.num {{ text-align: right; }}
img {{ display: block; }}
</style></head>
<body data-images-loaded="0" data-images-broken="0">
<h1>holefill batch</h1>
<p>{summary}. Click a column header to sort.</p>
<table id="files"><thead><tr>{head}<th>before / after</th></tr></thead>
<tbody>
{body}
</tbody></table>
<script>
function sortBy(column) {{
  var body = document.querySelector('#files tbody');
  var rows = Array.prototype.slice.call(body.rows);
  var dir = body.dataset.column == column && body.dataset.dir == 'up' ? -1 : 1;
  rows.sort(function (a, b) {{
    var x = a.cells[column].dataset.v, y = b.cells[column].dataset.v;
    var nx = parseFloat(x), ny = parseFloat(y);
    if (!isNaN(nx) && !isNaN(ny)) return dir * (nx - ny);
    return dir * x.localeCompare(y);
  }});
  rows.forEach(function (r) {{ body.appendChild(r); }});
  body.dataset.column = column; body.dataset.dir = dir > 0 ? 'up' : 'down';
}}
document.querySelectorAll('#files th').forEach(function (th, i) {{
  th.addEventListener('click', function () {{ sortBy(i); }});
}});
function countImages() {{
  var images = document.querySelectorAll('#files img'), ok = 0, broken = 0;
  images.forEach(function (im) {{ if (im.complete && im.naturalWidth > 0) ok++; else broken++; }});
  document.body.dataset.imagesLoaded = ok; document.body.dataset.imagesBroken = broken;
}}
window.addEventListener('load', countImages);
</script>
</body></html>
"""


def html_report(rows: List[dict], thumbnails: Dict[str, str]) -> str:
    """The self-contained summary page: a sortable table, the thumbnails embedded as PNG."""
    columns = [c for c in SUMMARY_FIELDS if c != "output"]
    head = "".join(f"<th>{html.escape(c.replace('_', ' '))}</th>" for c in columns)
    lines = []
    for row in rows:
        cells = []
        for c in columns:
            value = "" if row.get(c) is None else row[c]
            css = ' class="num"' if isinstance(value, (int, float)) else ""
            cells.append(f'<td{css} data-v="{html.escape(str(value))}">{html.escape(str(value))}</td>')
        picture = thumbnails.get(row["file"])
        if picture and row["status"] != "failed" and os.path.isfile(picture):
            encoded = base64.b64encode(Path(picture).read_bytes()).decode("ascii")
            cells.append(f'<td data-v=""><img alt="before and after" src="data:image/png;base64,{encoded}"></td>')
        else:
            cells.append('<td data-v=""></td>')
        lines.append(f'<tr class="{html.escape(row["status"])}">{"".join(cells)}</tr>')
    failed = sum(r["status"] == "failed" for r in rows)
    summary = f"{len(rows)} file(s), {failed} failed"
    return _PAGE.format(summary=html.escape(summary), head=head, body="\n".join(lines))


# ------------------------------------------------------------------------- progress


class Progress:
    """A one-line progress bar on a terminal (done/total, failures, rate, ETA); silent
    when ``stream`` is not a terminal."""

    def __init__(self, total: int, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.total, self.done, self.failed, self.start = total, 0, 0, time.monotonic()

    def update(self, row: dict) -> None:
        """Counts one finished file and redraws."""
        self.done += 1
        self.failed += row["status"] == "failed"
        if not self.enabled:
            return
        elapsed = max(time.monotonic() - self.start, 1e-9)
        rate = self.done / elapsed
        eta = (self.total - self.done) / rate if rate > 0 else 0.0
        width = 24
        filled = int(width * self.done / max(self.total, 1))
        self.stream.write(f"\r[{'#' * filled}{'-' * (width - filled)}] {self.done}/{self.total} files, "
                          f"{self.failed} failed, {rate:.2f} files/s, ETA {int(eta) // 60}:{int(eta) % 60:02d} ")
        self.stream.flush()

    def close(self) -> None:
        """Ends the line."""
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


# ----------------------------------------------------------------------------- run


def default_workers() -> int:
    """One worker per core this process may use."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1


def run(inputs: Sequence[str], out_dir: str, op: str = "fill", client=None, *, workers: Optional[int] = None,
        timeout: Optional[float] = None, resume: bool = False, thumbnails: bool = True, progress=None,
        **options: Any) -> List[dict]:
    """Runs ``op`` (``"fill"``, ``"clean"`` or ``"repair"``, with ``options`` as the single
    functions take them) on every file of ``inputs`` into ``out_dir`` and returns the
    summary rows (one per file: ``status`` ``"ok"``, ``"skipped"`` by ``resume`` or
    ``"failed"`` with ``error``), also written as ``batch.json``, ``batch.csv`` and
    ``index.html``.

    Without ``client`` the files run in a pool of ``workers`` processes (default: one per
    core), each with one Rust thread; ``timeout`` (seconds per file) kills a worker that
    takes longer. With a ``dask.distributed.Client`` each file is one task on its cluster.
    ``progress`` is a stream for the progress bar (drawn only on a terminal).
    """
    if op not in OPS:
        raise MeshError(f"unknown batch operation '{op}' (choose from {', '.join(OPS)})")
    if workers is not None and workers < 1:
        raise MeshError("workers must be at least 1")
    if timeout is not None and not timeout > 0:
        raise MeshError("timeout must be a positive number of seconds")
    if "threads" in options:
        raise MeshError("a batch runs the core on one thread per worker; set workers instead of threads")
    tasks = plan(inputs, out_dir)
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as exc:
        raise MeshError(f"cannot create output folder '{out_dir}': {exc.strerror or exc}") from None
    rows_by_path: Dict[str, dict] = {}
    bar = Progress(len(tasks), progress)

    def record(row: dict) -> None:
        rows_by_path[row["file"]] = row
        bar.update(row)

    todo = []
    for task in tasks:
        row = resumable_row(task, op, options) if resume else None
        if row is None:
            todo.append(task)
        else:
            record(row)
    try:
        if todo and client is None:
            _run_local(todo, op, options, workers or default_workers(), timeout, thumbnails, record)
        elif todo:
            _run_dask(todo, op, options, client, timeout, thumbnails, record)
    finally:
        bar.close()
        if _CAN_SYNC:
            os.sync()  # the files' writes were not fsync-ed one by one: make them durable now
        rows = [rows_by_path.get(t.path) or _row(t, "failed", error="not run: the batch was interrupted")
                for t in sorted(tasks, key=lambda t: t.rel)]
        write_summary(out_dir, rows, tasks)
    return rows
