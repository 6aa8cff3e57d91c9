#!/usr/bin/env python3
"""Fingerprints of the default fill's outputs, to show that a change which should not change
behaviour (a module move, a new report encoder) leaves every output identical.

The cases are the side-by-side benchmark's: disc-shaped holes cut from the closed models by
``holefill_rs.evaluate.cut_disc_hole`` (the benchmark's seeds ``1000 s + round(100 ratio)``,
the holed mesh compacted as the benchmark hands it to each tool), and the real open scans as
they are (welded and cleaned with ``clean(non_destructive=True)``). Each goes through
``holefill_rs.fill_holes`` with the default options; recorded per case are the SHA-256 of the
output's vertex array (float64) and face array (int64) and of the report (``to_dict()``, its
timings removed, as canonical JSON), and the report itself.

    python scripts/compare_outputs.py record /tmp/before.json          # on the old build
    python scripts/compare_outputs.py record /tmp/after.json           # on the new build
    python scripts/compare_outputs.py compare /tmp/before.json /tmp/after.json

``compare`` exits 1 and lists the cases that differ. ``--closed``, ``--open``, ``--ratios`` and
``--seeds`` narrow the set (defaults: the five smooth closed models, the 1-15 % ratios and five
seeds the benchmark's published table uses, 125 cut holes, and every real open scan).
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np

import holefill_rs as hf
from holefill_rs import evaluate as ev
from holefill_rs.bench.cases import case_seed

CLOSED = ("spot", "cow", "homer", "fandisk", "rocker-arm")
OPEN = ("stanford-bunny", "alligator", "woody", "teapot", "suzanne", "beetle")
RATIOS = (0.01, 0.03, 0.05, 0.10, 0.15)
SEEDS = 5


def models_dir() -> Path:
    """``../shared/data/models`` from the repository root."""
    return Path(__file__).resolve().parents[1].parent / "shared" / "data" / "models"


def load(name: str, where: Path):
    """A shared model welded and cleaned as the benchmark loads it."""
    v, f = hf.load_mesh(str(where / f"{name}.obj"))
    (v, f), _ = hf.clean((v, f), non_destructive=True)
    return np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)


def cases(closed, open_, ratios, seeds, where: Path):
    """``(label, vertices, faces)`` of every case, in a fixed order."""
    for name in closed:
        v, f = load(name, where)
        for ratio in ratios:
            for s in range(seeds):
                seed = case_seed(ratio, s)
                try:
                    kept, _removed = ev.cut_disc_hole(v, f, ratio, seed=seed)
                except ValueError as exc:
                    print(f"  {name} {ratio:g} seed {seed}: no disc ({exc})", file=sys.stderr)
                    continue
                kv, kf = ev.compact(v, kept)
                yield f"cut {name} {ratio:g} seed {seed}", kv, kf
    for name in open_:
        v, f = load(name, where)
        yield f"open {name}", v, f


def without_timings(x):
    """``x`` with every key naming a time in seconds removed, recursively."""
    if isinstance(x, dict):
        return {k: without_timings(v) for k, v in x.items() if "seconds" not in k}
    if isinstance(x, list):
        return [without_timings(v) for v in x]
    return x


def report_dict(report) -> dict:
    if hasattr(report, "to_dict"):
        return report.to_dict()
    return dataclasses.asdict(report)


def sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def fingerprint(v, f, threads) -> dict:
    (ov, of), report = hf.fill_holes((v, f), threads=threads)
    ov = np.ascontiguousarray(np.asarray(ov, dtype=np.float64))
    of = np.ascontiguousarray(np.asarray(of, dtype=np.int64))
    rep = without_timings(report_dict(report))
    canon = json.dumps(rep, sort_keys=True, default=str)
    return dict(vertices=sha(ov.tobytes()), faces=sha(of.tobytes()), shape=[len(ov), len(of)],
                report_sha=sha(canon.encode()), report=rep)


def record(args) -> int:
    where = Path(args.models) if args.models else models_dir()
    if not where.is_dir():
        print(f"models folder {where} not found", file=sys.stderr)
        return 2
    out = {}
    start = time.perf_counter()
    for label, v, f in cases(args.closed, args.open, args.ratios, args.seeds, where):
        out[label] = fingerprint(v, f, args.threads)
        print(f"  {label}: {out[label]['shape']}", file=sys.stderr)
    meta = dict(cases=len(out), threads=args.threads, seconds=round(time.perf_counter() - start, 1),
                version=getattr(hf, "__version__", None))
    Path(args.out).write_text(json.dumps(dict(meta=meta, cases=out), indent=1, sort_keys=True))
    print(f"{len(out)} cases recorded into {args.out} in {meta['seconds']} s")
    return 0


def compare(args) -> int:
    a = json.loads(Path(args.a).read_text())["cases"]
    b = json.loads(Path(args.b).read_text())["cases"]
    differ = []
    for label in sorted(set(a) | set(b)):
        if label not in a or label not in b:
            differ.append(f"{label}: only in {'the first' if label in a else 'the second'}")
            continue
        keys = [k for k in ("vertices", "faces", "report_sha") if a[label][k] != b[label][k]]
        if keys:
            differ.append(f"{label}: {', '.join(keys)} differ")
    for line in differ:
        print(line)
    print(f"{len(set(a) & set(b))} cases in both, {len(differ)} differ")
    return 1 if differ else 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("record", help="fill every case and write the fingerprints")
    r.add_argument("out")
    r.add_argument("--models", help="the shared models folder (default ../shared/data/models)")
    r.add_argument("--closed", nargs="*", default=list(CLOSED))
    r.add_argument("--open", nargs="*", default=list(OPEN))
    r.add_argument("--ratios", nargs="*", type=float, default=list(RATIOS))
    r.add_argument("--seeds", type=int, default=SEEDS)
    r.add_argument("--threads", type=int, default=None, help="fill_holes threads (default: as the benchmark, "
                   "the library's default)")
    c = sub.add_parser("compare", help="compare two recordings")
    c.add_argument("a")
    c.add_argument("b")
    args = p.parse_args(argv)
    return record(args) if args.command == "record" else compare(args)


if __name__ == "__main__":
    sys.exit(main())
