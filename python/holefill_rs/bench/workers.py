"""One worker process per tool group, so that a peer that crashes or hangs is recorded as
such and the run goes on; imports are warmed on a small mesh before anything is timed,
and the time and peak memory of each call are measured in the worker.
"""

from __future__ import annotations

import importlib.util
import multiprocessing as mp
import os
import resource
import time
import traceback
from typing import Dict, List, Sequence, Tuple

import numpy as np

from .. import evaluate
from .meshes import icosphere
from .metrics import compact


def _rss_mb() -> float:
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError):
        return float("nan")


def _peak_mb() -> float:
    """Peak resident set of this process (since the last :func:`_reset_peak`), MiB."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except (OSError, ValueError):
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def _reset_peak() -> bool:
    """Resets the kernel's peak-RSS mark of this process (Linux ``clear_refs`` 5)."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def _warm_mesh() -> Tuple[np.ndarray, np.ndarray]:
    v, f = icosphere(2)
    keep = v[f].mean(axis=1)[:, 2] < 0.8
    return compact(v, f[keep])


def _worker_main(conn, names: List[str], log_path: str) -> None:
    """Worker loop: import and warm the tools, then fill what the parent sends."""
    try:
        fd = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.close(fd)
    except OSError:
        pass
    tools = {n: evaluate.get_tool(n) for n in names}
    status = {}
    wv, wf = _warm_mesh()
    for name, tool in tools.items():
        ok, info = tool.available()
        warm_error = None
        if ok:
            try:
                tool.fill(wv, wf)
            except Exception as exc:  # noqa: BLE001 - reported, the tool still runs
                warm_error = f"{type(exc).__name__}: {exc}"
        status[name] = dict(available=ok, info=info, warm_error=warm_error)
    conn.send(("ready", status, _rss_mb()))
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        if msg is None:
            return
        name, v, f = msg
        tool = tools[name]
        reset = _reset_peak()
        before = _rss_mb()
        try:
            out_v, out_f = tool.fill(v, f)
            conn.send(dict(status="ok", vertices=out_v, faces=out_f, seconds=tool.last_seconds,
                           total_seconds=tool.last_total_seconds, notes=tool.last_notes[:20],
                           rss_before_mb=before, peak_mb=_peak_mb(), peak_reset=reset))
        except Exception as exc:  # noqa: BLE001 - the tool's failure is a result
            conn.send(dict(status="error", error=f"{type(exc).__name__}: {exc}".splitlines()[0][:300],
                           trace=traceback.format_exc()[-2000:], rss_before_mb=before, peak_mb=_peak_mb()))


class Worker:
    """One subprocess running the named tools (of one group). ``call`` fills a mesh with
    one of them and returns a dict with ``status`` ``ok``, ``error``, ``crash`` or
    ``timeout``; a crashed or timed-out worker is restarted on the next call."""

    def __init__(self, names: Sequence[str], log_path: str, start_timeout: float = 300.0):
        self.names = list(names)
        self.log_path = log_path
        self.start_timeout = start_timeout
        self.proc = None
        self.conn = None
        self.status: Dict[str, dict] = {}
        self.baseline_mb = float("nan")

    def start(self) -> Dict[str, dict]:
        """Starts the process and waits until its tools are imported and warmed; returns what
        each tool reported (available, version or reason, warm-up error)."""
        ctx = mp.get_context("spawn")
        parent, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child, self.names, self.log_path), daemon=True)
        self.proc.start()
        child.close()
        self.conn = parent
        if not parent.poll(self.start_timeout):
            self.kill()
            raise RuntimeError(f"worker for {', '.join(self.names)} did not start in {self.start_timeout:.0f} s")
        try:
            _, self.status, self.baseline_mb = parent.recv()
        except EOFError:
            code = self.proc.exitcode if self.proc else None
            self.kill()
            raise RuntimeError(f"worker for {', '.join(self.names)} died while warming up (exit code {code}; "
                               f"see {self.log_path})") from None
        return self.status

    def kill(self) -> None:
        """Kills the process (if it runs) without waiting for it to finish its call."""
        if self.proc is not None:
            if self.proc.is_alive():
                self.proc.kill()
            self.proc.join(5)
        self.proc, self.conn = None, None

    def close(self) -> None:
        """Asks the process to end, then kills it if it has not within 10 s."""
        if self.conn is not None:
            try:
                self.conn.send(None)
            except (OSError, BrokenPipeError):
                pass
        if self.proc is not None:
            self.proc.join(10)
        self.kill()

    def call(self, name: str, vertices: np.ndarray, faces: np.ndarray, timeout: float) -> dict:
        """Fills ``(vertices, faces)`` with the tool ``name`` in the worker, waiting at most
        ``timeout`` seconds (the worker is started, or restarted after a crash, first)."""
        if self.proc is None or not self.proc.is_alive():
            self.start()
        start = time.perf_counter()
        try:
            self.conn.send((name, vertices, faces))
            if not self.conn.poll(timeout):
                self.kill()
                return dict(status="timeout", error=f"no result in {timeout:.0f} s", wall=time.perf_counter() - start)
            out = self.conn.recv()
        except (EOFError, OSError, BrokenPipeError):
            code = self.proc.exitcode if self.proc is not None else None
            if self.proc is not None:
                self.proc.join(5)
                code = self.proc.exitcode
            self.kill()
            return dict(status="crash", error=f"worker died (exit code {code})", wall=time.perf_counter() - start)
        out["wall"] = time.perf_counter() - start
        out["baseline_mb"] = self.baseline_mb
        return out


def tool_availability(names: Sequence[str]) -> Dict[str, Tuple[bool, str]]:
    """Cheap check in this process: is each tool's top-level package installed at all?"""
    out = {}
    for name in names:
        tool = evaluate.get_tool(name)
        top = tool.module.split(".")[0]
        try:
            found = importlib.util.find_spec(top) is not None
        except (ImportError, ValueError):
            found = False
        out[name] = (found, "" if found else f"not installed (module {top} not found)")
    return out




def tool_groups(names: Sequence[str]) -> Dict[str, List[str]]:
    """The tools of ``names`` by the group (worker process) they run in, in their order."""
    groups: Dict[str, List[str]] = {}
    for n in names:
        groups.setdefault(evaluate.get_tool(n).group, []).append(n)
    return groups
