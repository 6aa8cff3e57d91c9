"""The scaling run: time and peak memory of a tool against the length of a hole's boundary
and against the size of the mesh.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import List, Tuple

from .. import evaluate
from .meshes import graded_sphere_hole, torus_with_hole
from .metrics import edge_topology
from .profile import Profile
from .workers import Worker


def run_scaling(tools: List[str], profile: Profile, log_dir: Path, log) -> List[dict]:
    """Time and peak memory of each tool against boundary length and mesh size. Sizes run
    ascending in one fresh worker per tool and series; a series stops when a fill took
    longer than ``profile.scaling_cap_s`` (or its conversions more than three times that),
    failed, or is predicted from the last two sizes to exceed those limits."""
    rows = []
    cap = profile.scaling_cap_s
    series = [("boundary", profile.boundary_sizes), ("mesh", profile.mesh_sizes)]
    for name in tools:
        for kind, sizes in series:
            worker = Worker([name], str(log_dir / f"scaling-{evaluate.get_tool(name).group}.log"))
            try:
                worker.start()
            except RuntimeError as exc:
                rows.append(dict(tool=name, series=kind, size=None, status="crash", error=str(exc)))
                continue
            done: List[Tuple[int, float, float]] = []
            sizes = sorted(sizes)
            for i, size in enumerate(sizes):
                if kind == "boundary":
                    v, f = graded_sphere_hole(int(size))
                else:
                    v, f = torus_with_hole(int(size))
                bnd = edge_topology(v, f)["boundary_edges"] if kind == "boundary" or len(f) < 400_000 else None
                r = worker.call(name, v, f, max(3 * cap, 30.0))
                row = dict(tool=name, series=kind, size=int(size), faces=len(f), boundary_edges=bnd,
                           status=r["status"], error=r.get("error"))
                if r["status"] == "ok":
                    row.update(seconds=r["seconds"], total_seconds=r["total_seconds"],
                               new_faces=int(len(r["faces"]) - len(f)),
                               peak_mb=r["peak_mb"] - (r["rss_before_mb"] if r.get("peak_reset")
                                                       else r["baseline_mb"]))
                    if kind == "boundary":
                        row["closed"] = edge_topology(r["vertices"], r["faces"])["boundary_edges"] == 0
                    done.append((int(size), r["seconds"], r["total_seconds"]))
                rows.append(row)
                del v, f, r
                log(f"    {name:40s} {kind:8s} {size:>9}: {row['status']}"
                    + (f" {row['seconds'] * 1e3:.1f} ms" if row["status"] == "ok" else f" ({row.get('error')})"))
                rest = sizes[i + 1:]
                if not rest:
                    break
                why = None
                if row["status"] != "ok":
                    why = f"{row['status']} at {size}"
                elif row["seconds"] > cap or row["total_seconds"] > 3 * cap:
                    why = f"{row['seconds']:.1f} s ({row['total_seconds']:.1f} s with conversions) at {size}"
                elif len(done) >= 2:
                    (s0, t0, u0), (s1, t1, u1) = done[-2], done[-1]
                    step = math.log(rest[0] / s1) / math.log(s1 / s0)  # the next step in last steps
                    linear = rest[0] / s1
                    pred_t = t1 * max((t1 / max(t0, 1e-9)) ** step, linear)
                    pred_u = u1 * max((u1 / max(u0, 1e-9)) ** step, linear)
                    if pred_t > cap or pred_u > 3 * cap:
                        why = f"predicted {pred_t:.0f} s ({pred_u:.0f} s with conversions) at {rest[0]}"
                if why:
                    rows.append(dict(tool=name, series=kind, size=None, status="capped",
                                     error=f"sizes {', '.join(map(str, rest))} not run ({why}; cap {cap:g} s)"))
                    break
            worker.close()
    return rows
