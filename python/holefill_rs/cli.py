"""The ``holefill`` command line.

Every error a user can cause (missing or broken file, bad option) prints one line on
stderr and exits with status 2; nothing is written in that case. Outputs are written
atomically (temporary file, then rename).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, List, Optional

from .errors import MeshError

EXIT_INPUT_ERROR = 2
EXIT_INTERNAL_ERROR = 1
EXIT_HOLES_LEFT_OPEN = 3


class Console:
    """Messages and progress on stderr, governed by ``-q``/``-v``."""

    def __init__(self, quiet: bool = False, verbose: bool = False, stream=None):
        self.quiet = quiet
        self.verbose = verbose
        self.stream = stream if stream is not None else sys.stderr

    def info(self, message: str) -> None:
        """A normal message (hidden by ``-q``)."""
        if not self.quiet:
            print(message, file=self.stream)

    def debug(self, message: str) -> None:
        """A detail shown only with ``-v``."""
        if self.verbose and not self.quiet:
            print(message, file=self.stream)

    @contextmanager
    def stage(self, name: str, index: int, total: int) -> Iterator[None]:
        """Runs a stage; if it lasts longer than about a second and stderr is a terminal,
        a progress line with the stage and the elapsed time is drawn until it ends."""
        start = time.perf_counter()
        done = threading.Event()
        interactive = not self.quiet and hasattr(self.stream, "isatty") and self.stream.isatty()

        def draw() -> None:
            if done.wait(1.0):
                return
            spinner = "|/-\\"
            i = 0
            while not done.wait(0.1):
                bar = "#" * index + "-" * (total - index)
                elapsed = time.perf_counter() - start
                self.stream.write(f"\r[{bar}] {index}/{total} {name} {spinner[i % 4]} {elapsed:5.1f} s")
                self.stream.flush()
                i += 1
            self.stream.write("\r" + " " * (len(name) + total + 30) + "\r")
            self.stream.flush()

        thread = threading.Thread(target=draw, daemon=True) if interactive else None
        if thread:
            thread.start()
        try:
            yield
        finally:
            done.set()
            if thread:
                thread.join()
            self.debug(f"{name}: {time.perf_counter() - start:.3f} s")


def write_json(path: str, data: dict) -> None:
    """Writes ``data`` as JSON to ``path`` atomically (:func:`holefill_rs.io.write_json`,
    imported only when a report is written, so that ``--help`` stays quick)."""
    from .io import write_json as write_json_atomically

    write_json_atomically(path, data)


def _check_figure_path(path: str, detail: bool) -> None:
    if not detail:
        raise MeshError("--figure shows the detail recovery: add --detail")
    if Path(path).suffix.lower() != ".png":
        raise MeshError(f"cannot write '{path}': the figure is a PNG (use a .png name)")
    if not Path(path).resolve().parent.is_dir():
        raise MeshError(f"cannot write '{path}': directory '{Path(path).resolve().parent}' does not exist")


def _check_output_path(path: str) -> None:
    """:func:`holefill_rs.io.check_output_path`, imported when first needed (``--help`` stays fast)."""
    from .io import check_output_path

    check_output_path(path)


def _tell_attributes(console: "Console", report) -> None:
    """What the attributes' report says: what was carried on -v, what was lost always."""
    if report is None:
        return
    if report.carried:
        console.debug(f"  attributes kept: {', '.join(report.carried)}")
    if report.interpolated:
        console.debug(f"  attributes of new vertices: {', '.join(report.interpolated)}")
    for line in report.dropped:
        console.info(f"  attributes: {line}")


def _hole_table(report) -> str:
    lines = [
        f"{'#':>4} {'edges':>7} {'perimeter':>11} {'area':>11} {'planarity':>10} {'simple':>7} "
        f"{'border':>7} {'class':>7}"
    ]
    for i, h in enumerate(report.holes):
        lines.append(
            f"{i:>4} {h.edge_count:>7} {h.perimeter:>11.5g} {h.projected_area:>11.4g} {h.planarity:>10.4f} "
            f"{'yes' if h.projection_is_simple else 'no':>7} {'yes' if h.is_outer_border else 'no':>7} "
            f"{h.size_class:>7}"
        )
    return "\n".join(lines)


def cmd_holes(args, console: Console) -> int:
    """``holefill holes IN [--json]``."""
    from . import api, io

    with console.stage("reading", 1, 3):
        mesh = io.load_mesh(args.input)
    if not args.no_clean:
        with console.stage("welding", 2, 3):
            mesh, _ = api.clean(mesh, non_destructive=True)
    with console.stage("detecting holes", 3, 3):
        report = api.detect_holes(mesh)
    if args.json:
        data = {"input": str(args.input), **report.to_dict()}
        print(json.dumps(data, indent=2))
    else:
        nm = report.nonmanifold
        print(f"{args.input}: {report.vertices} vertices, {report.faces} faces, {len(report)} hole(s)")
        if not nm.is_manifold:
            print(
                f"non-manifold: {nm.nonmanifold_edges} edge(s) with >2 faces, {nm.inconsistent_edges} "
                f"inconsistently oriented edge(s), {nm.nonmanifold_vertices} vertex(es) with several fans"
            )
        if len(report):
            print(_hole_table(report))
    return 0


def cmd_clean(args, console: Console) -> int:
    """``holefill clean IN -o OUT [--report R.json]``."""
    from . import api, io

    _check_output_path(args.output)
    options = {
        "weld_tolerance": None if args.no_weld else args.weld_tolerance,
        "min_component_area_ratio": args.min_component_area,
        "resolve_illegal_edges": not args.keep_illegal_edges,
        "fix_orientation": not args.keep_orientation,
        "remove_unreferenced_vertices": not args.keep_unreferenced,
        "split_nonmanifold_vertices": not args.keep_nonmanifold_vertices,
    }
    with console.stage("reading", 1, 3):
        mesh = io.load_mesh(args.input, attributes=True)
    with console.stage("cleaning", 2, 3):
        cleaned, report = api.clean(mesh, **options)
    with console.stage("writing", 3, 3):
        io.save_mesh(args.output, *cleaned[:2], attributes=cleaned[2])
        if args.report:
            write_json(args.report, {"input": str(args.input), "output": str(args.output), "clean": report.to_dict()})
    r = report
    console.info(
        f"{args.input}: {r.input_faces} -> {r.output_faces} faces; welded {r.vertices_welded} vertices, "
        f"flipped {r.faces_flipped} faces, removed {r.degenerate_faces_removed + r.duplicate_faces_removed} "
        f"degenerate/duplicate, {r.faces_removed_for_illegal_edges} for illegal edges, "
        f"{r.faces_removed_small_components} in {r.components_removed} small component(s); wrote {args.output}"
    )
    _tell_attributes(console, r.attributes)
    return 0


def cmd_fill(args, console: Console) -> int:
    """``holefill fill IN -o OUT [--method M] [--report R.json] ...``."""
    from . import api, io

    _check_output_path(args.output)
    if args.figure:
        _check_figure_path(args.figure, args.detail)
    mesh = None
    if not args.figure and not args.detail and args.guide == "fairing":
        with console.stage("reading, filling holes, writing", 1, 1):
            report, mesh = _fill_in_core(args)
        if report is not None:
            return _tell_fill(args, console, report)
    if mesh is None:
        with console.stage("reading", 1, 3):
            mesh = io.load_mesh(args.input, attributes=True)
    with console.stage("filling holes", 2, 3):
        filled, report = api.fill_holes(mesh, holes=args.holes, threads=args.threads, **_fill_options(args))
    with console.stage("writing", 3, 3):
        if args.figure:
            from .detail.figure import save_detail_figure

            smooth, _ = api.fill_holes(mesh, holes=args.holes, threads=args.threads,
                                       **{**_fill_options(args), "detail": False})
            save_detail_figure(mesh[:2], smooth[:2], filled[:2], report, args.figure)
        io.save_mesh(args.output, *filled[:2], attributes=filled[2])
    return _tell_fill(args, console, report)


def _fill_in_core(args):
    """``holefill fill``'s read, fill and write in the core (``_core.fill_file``: the mesh
    never becomes numpy arrays): ``(report, None)`` once the output is written, or ``(None,
    mesh)`` with the file's ``(vertices, faces, attributes)`` when it carries attributes
    (they are carried over in Python)."""
    from . import _core, api, io
    from .carry import AttributeReport

    options = _fill_options(args)
    for key in ("detail", "eta", "detail_radius", "guide"):
        del options[key]
    holes = None if args.holes is None else [int(i) for i in args.holes]
    try:
        raw, arrays = _core.fill_file(args.input, args.output, holes=holes, threads=args.threads, **options)
    except UnicodeEncodeError:
        raise io._error("read", args.input, "the path cannot be encoded") from None
    if raw is None:
        return None, (*arrays[:2], io._to_attributes(*arrays[2:]))
    data = api._report_data(raw)
    data["attributes"] = AttributeReport()
    return api.FillReport(**data), None


def _tell_fill(args, console: Console, report) -> int:
    """Writes ``--report`` and tells what ``holefill fill`` did; its exit status."""
    if args.report:
        write_json(args.report, {"input": str(args.input), "output": str(args.output), **report.to_dict()})
    console.info(
        f"{args.input}: {len(report.holes)} hole(s): {report.filled} filled, {report.left_open} left open, "
        f"{report.excluded} excluded; {report.input_faces} -> {report.output_faces} faces; wrote {args.output}"
    )
    for h in report.holes:
        if h.status == "filled":
            console.debug(f"  hole {h.index}: {h.boundary_edges} edges, {h.method}, +{h.new_faces} faces")
            if h.shape_note:
                console.info(f"  hole {h.index}: {h.shape_note}")
            if h.detail is not None:
                d = h.detail
                console.info(f"  hole {h.index}: detail {d['status'].replace('_', ' ')}"
                             + (f": {d['reason']}" if d.get("reason") else
                                f" from {d['target_patches']} patch(es), alignment error {d['alignment_error']:.3g}"))
        else:
            console.info(f"  hole {h.index} ({h.boundary_edges} edges) {h.status.replace('_', ' ')}: {h.reason}")
    _tell_attributes(console, report.attributes)
    return EXIT_HOLES_LEFT_OPEN if args.strict and report.left_open else 0


def cmd_repair(args, console: Console) -> int:
    """``holefill repair IN -o OUT [--report R.json] [--keep-borders] [--strict] ...``."""
    from . import api, io

    _check_output_path(args.output)
    with console.stage("reading", 1, 3):
        mesh = io.load_mesh(args.input, attributes=True)
    with console.stage("repairing", 2, 3):
        (vertices, faces, attributes), report = api.repair(mesh, keep_borders=args.keep_borders,
                                                           max_rounds=args.max_rounds, threads=args.threads)
    with console.stage("writing", 3, 3):
        io.save_mesh(args.output, vertices, faces, attributes=attributes)
        if args.report:
            write_json(args.report, {"input": str(args.input), "output": str(args.output), **report.to_dict()})
    r = report
    console.info(
        f"{args.input}: {r.input_faces} -> {r.output_faces} faces; {r.intersecting_pairs} self-intersecting pair(s) "
        f"found, {r.faces_removed} face(s) removed ({100 * r.area_removed_share:.3g}% of the area; "
        f"{r.faces_removed_intersecting} intersecting, {r.faces_removed_widening} widening, {r.faces_removed_inside} "
        f"in {r.pieces_removed_inside} piece(s) inside another), {r.holes_filled} hole(s) filled in {r.rounds} "
        f"round(s); wrote {args.output}"
    )
    for stage, seconds in r.stages.items():
        console.debug(f"  {stage}: {seconds:.3f} s")
    _tell_attributes(console, r.attributes)
    for line in r.left:
        console.info(f"  left: {line}")
    return EXIT_HOLES_LEFT_OPEN if args.strict and r.left else 0


def cmd_batch(args, console: Console) -> int:
    """``holefill batch IN... -o OUTDIR [--op OP] [fill options] [--workers N] ...``."""
    from . import batch

    options = _fill_options(args) if args.op == "fill" else {}
    client = None
    if args.scheduler:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise MeshError("--scheduler needs Dask: pip install 'holefill[dask]'") from None
        if args.scheduler == "local":
            cluster = LocalCluster(n_workers=args.workers or batch.default_workers(), threads_per_worker=1,
                                   processes=True, dashboard_address=None)
            client = Client(cluster)
        else:
            try:
                client = Client(args.scheduler, timeout=30)
            except (OSError, TimeoutError, ValueError) as exc:
                raise MeshError(f"cannot reach the Dask scheduler '{args.scheduler}': {exc}") from None
    try:
        rows = batch.run(args.inputs, args.output, args.op, client, workers=args.workers, timeout=args.timeout,
                         resume=args.resume, thumbnails=not args.no_thumbnails,
                         progress=None if args.quiet else console.stream, **options)
    finally:
        if client is not None:
            client.close()
            if args.scheduler == "local":
                cluster.close()
    failed = [r for r in rows if r["status"] == "failed"]
    skipped = sum(r["status"] == "skipped" for r in rows)
    for r in failed:
        console.info(f"  failed: {r['file']}: {r['error']}")
    console.info(f"{len(rows)} file(s): {len(rows) - len(failed) - skipped} done, {skipped} skipped (resumed), "
                 f"{len(failed)} failed; wrote {args.output}/batch.json, batch.csv, index.html")
    return 1 if failed else 0


def _add_fill_options(p: argparse.ArgumentParser) -> None:
    """The options of a fill, shared by ``fill`` and ``batch``."""
    p.add_argument("--method", default="auto", choices=["auto", "cdt", "split", "afm", "eafm", "minweight"],
                   help="fill method (default: auto, chosen per hole)")
    p.add_argument("--max-hole-edges", type=_positive_int, metavar="N", help="leave holes with more than N edges open")
    p.add_argument("--max-hole-diameter", type=_positive_float, metavar="D",
                   help="leave holes wider than D open")
    p.add_argument("--keep-borders", action="store_true",
                   help="leave the outer border of each open surface open")
    p.add_argument("--fair", default="auto", choices=["none", "implicit", "harmonic", "biharmonic", "triharmonic", "auto"],
                   help="fairing of the new vertices (default: auto, per hole triharmonic or biharmonic, whichever predicts "
                        "the mesh around the hole better; triharmonic: curvature-continuous; biharmonic: thin plate, "
                        "tangent-continuous)")
    p.add_argument("--guide", default="fairing", choices=["fairing", "learned"],
                   help="shape of the new vertices: the fairing alone (default) or moved to the learned completion")
    p.add_argument("--refine", action=argparse.BooleanOptionalAction, default=True,
                   help="refine patches to the edge length of the mesh around each hole (default: on)")
    p.add_argument("--density", type=_positive_float, default=1.0, metavar="F",
                   help="target edge length of refinement relative to the ring around the hole (default 1.0)")
    p.add_argument("--no-clean", action="store_true",
                   help="do not weld identical positions or fix orientation before filling")
    p.add_argument("--keep-pierced", action="store_true",
                   help="leave open the holes whose own loop passes through the mesh (by default they are "
                        "filled, their patches crossing only what the loop crosses)")
    p.add_argument("--detail", action="store_true",
                   help="recover surface detail in the filled patches from the most similar parts of the mesh "
                        "(EMD of the mean curvature, HKS patch matching)")
    p.add_argument("--eta", type=_eta_list, default=(1.0, 1.0, 1.0), metavar="A,B,C",
                   help="weights of the detail's IMFs, finest first (default 1,1,1; >1 enhances, <1 smooths)")
    p.add_argument("--detail-radius", type=_positive_float, metavar="R",
                   help="patch radius of the detail search (default: from each hole's size)")


def _fill_options(args) -> dict:
    """The keyword arguments of ``fill_holes`` that :func:`_add_fill_options` set."""
    return dict(method=args.method, max_hole_edges=args.max_hole_edges, max_hole_diameter=args.max_hole_diameter,
                keep_borders=args.keep_borders, fair=args.fair, refine=args.refine, density=args.density,
                clean_first=not args.no_clean, fill_pierced_loops=not args.keep_pierced, detail=args.detail,
                eta=args.eta, detail_radius=args.detail_radius, guide=args.guide)


def _eta_list(text: str) -> tuple:
    try:
        values = tuple(float(t) for t in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got '{text}'") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected comma-separated finite numbers, got '{text}'")
    return values


def _index_list(text: str) -> List[int]:
    try:
        values = [int(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated hole indices, got '{text}'") from None
    if any(v < 0 for v in values):
        raise argparse.ArgumentTypeError("hole indices must be >= 0")
    return values


def _positive(convert, what: str, allow_zero: bool = False):
    """An argparse type: ``convert(text)``, refused unless finite and > 0 (or 0 with ``allow_zero``)."""

    def parse(text: str):
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got '{text}'") from None
        if not ((value > 0 or (allow_zero and value == 0)) and value != float("inf")):
            raise argparse.ArgumentTypeError(f"expected {what}, got '{text}'")
        return value

    return parse


_positive_int = _positive(int, "a positive integer")
_non_negative_int = _positive(int, "an integer >= 0", allow_zero=True)
_positive_float = _positive(float, "a positive number")


def _size(text: str) -> str:
    """An argparse type: a memory size as ``HOLEFILL_MAX_MEMORY`` takes it (``512M``, ``4G``)."""
    import re

    if not re.fullmatch(r"\s*(\d+(\.\d*)?|\.\d+)\s*([KMGT]i?B?)?\s*", text, flags=re.IGNORECASE) or not float(
            re.match(r"\s*([\d.]+)", text).group(1)) > 0:
        raise argparse.ArgumentTypeError(f"expected a size such as 512M or 4G, got '{text}'")
    return text.strip()


def cmd_demo(args, console: Console) -> int:
    """``holefill demo [OUTDIR]``: the README's demo on a generated mesh."""
    from . import demo

    demo.run(args.outdir, console)
    return 0


def _name_list(text: str) -> List[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def _ratio_list(text: str) -> List[float]:
    try:
        values = [float(t) / 100.0 for t in text.split(",") if t.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated percentages, got '{text}'") from None
    if not values or any(not 0 < v < 1 for v in values):
        raise argparse.ArgumentTypeError("missing-area percentages must be between 0 and 100")
    return values


def cmd_bench(args, console: Console) -> int:
    """``holefill bench [--quick] [--out DIR] ...``: the side-by-side benchmark."""
    from . import benchmark

    command = "holefill bench" + (" --quick" if args.quick else "")
    benchmark.run(
        quick=args.quick, out_dir=args.out, models_dir=args.models_dir, tools=args.tools,
        closed_models=args.closed_models, open_models=args.open_models, ratios=args.ratios, seeds=args.seeds,
        scaling=False if args.no_scaling else None, report_name=args.report_name,
        command=args.command_label or command, peer_cache=args.peer_cache, jobs=args.jobs, log=(lambda m: None) if args.quiet else console.info,
    )
    return 0


def _read_points_file(path: str, what: str):
    """``x y`` (or ``x,y``) pixel positions, one per line, ``#`` comments."""
    import numpy as np

    try:
        with open(path, "r", encoding="utf-8") as fh:
            rows = []
            for k, line in enumerate(fh, 1):
                line = line.split("#", 1)[0].replace(",", " ").split()
                if not line:
                    continue
                if len(line) != 2:
                    raise MeshError(f"cannot read {what} '{path}': line {k} does not have two numbers")
                rows.append([float(line[0]), float(line[1])])
    except (OSError, UnicodeDecodeError) as exc:
        raise MeshError(f"cannot read {what} '{path}': {exc.strerror if isinstance(exc, OSError) else 'not text'}") from None
    except ValueError:
        raise MeshError(f"cannot read {what} '{path}': not a number") from None
    return np.asarray(rows, dtype=float).reshape(-1, 2)


def cmd_image(args, console: Console) -> int:
    """``holefill image IN.png -o OUT.ply [--figure F.png] [--report R.json] ...``."""
    from . import planar

    _check_output_path(args.output)
    for extra, what in ((args.figure, "figure"), (args.report, "report")):
        if extra and not Path(extra).resolve().parent.is_dir():
            raise MeshError(f"cannot write '{extra}': directory '{Path(extra).resolve().parent}' does not exist")
    if args.figure and Path(args.figure).suffix.lower() != ".png":
        raise MeshError(f"cannot write '{args.figure}': the figure is a PNG (use a .png name)")
    control = _read_points_file(args.points, "points") if args.points else None
    boundary = _read_points_file(args.boundary_points, "boundary points") if args.boundary_points else None
    region = _read_points_file(args.hole_region, "hole region") if args.hole_region else None
    options = planar.PlanarOptions(
        sigma=args.sigma, canny_low=args.canny_low, canny_high=args.canny_high, boundary_source=args.boundary,
        outlier_distance=args.outlier_distance, spacing=args.spacing, duplicate_tolerance=args.duplicate_tolerance,
        interior_points=not args.no_interior_points, constraint=args.constraint,
        hole_rule="region" if region is not None else args.holes, hole_factor=args.hole_factor,
        hole_region=region, method=args.method, edge_length=args.edge_length,
    )
    with console.stage("meshing the image", 1, 2):
        result = planar.mesh_from_image(args.input, options, control_points=control, boundary_points=boundary)
    with console.stage("writing", 2, 2):
        result.save_mesh(args.output)
        if args.figure:
            planar.save_figure(result, args.figure)
        if args.report:
            write_json(args.report, {"input": str(args.input), "output": str(args.output), **result.report()})
    c, t = result.counts, result.table()
    console.info(
        f"{args.input}: {c['scanline_points']} scanline points, {c['boundary_points']} on the boundary; control points "
        f"{c['control_points_before']} -> {c['control_points_after']}; {len(result.fills)} hole(s) filled with "
        f"{args.method.upper()}; vertices {t['vertices_before']} -> {t['vertices_after']}, triangles "
        f"{t['triangles_before']} -> {t['triangles_after']} ({t['fill_time_s'] * 1e3:.2f} ms); wrote {args.output}"
    )
    for f in result.fills:
        if f.status != "filled":
            console.info(f"  hole {f.index} ({f.loop_vertices} edges) left open: {f.reason}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``holefill`` argument parser with all its subcommands."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("-q", "--quiet", action="store_true", help="print only results and errors")
    common.add_argument("-v", "--verbose", action="store_true", help="print timings of each stage")
    common.add_argument("--max-memory", type=_size, metavar="SIZE",
                        help="refuse input files that would need more memory than SIZE (e.g. 4G; default: the "
                             "machine's physical memory)")

    parser = argparse.ArgumentParser(
        prog="holefill",
        description="Find and fill holes in triangle meshes (OBJ, PLY, STL, OFF).",
        parents=[common],
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("holes", parents=[common], help="list the holes (boundary loops) of a mesh",
                       description="List every boundary loop of a mesh with its measures.")
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument("--json", action="store_true", help="print a JSON object {\"holes\": [...], ...}")
    p.add_argument("--no-clean", action="store_true",
                   help="take the connectivity as it is (by default identical positions are welded first, "
                        "as `fill` does, so that seams of a file are not taken for holes)")
    p.set_defaults(func=cmd_holes)

    p = sub.add_parser("fill", parents=[common], help="fill the holes of a mesh",
                       description="Fill every hole (or the selected ones) so that the result is closed, "
                                   "manifold, oriented and free of new self-intersections; original vertices "
                                   "and faces are kept unchanged. A hole no method can fill cleanly is left "
                                   "open and reported.")
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output mesh file")
    p.add_argument("--report", metavar="R.json", help="write a JSON report: per hole method, tries, sizes, time")
    p.add_argument("--holes", type=_index_list, metavar="I,J,...",
                   help="fill only these holes (indices as `holefill holes` lists them)")
    p.add_argument("--threads", type=_positive_int, metavar="N", help="worker threads (default: all cores)")
    _add_fill_options(p)
    p.add_argument("--figure", metavar="F.png",
                   help="with --detail: write a PNG of the holed input, the smooth fill, the detailed fill and "
                        "the source regions")
    p.add_argument("--strict", action="store_true", help="exit with status 3 when a hole is left open")
    p.set_defaults(func=cmd_fill)

    p = sub.add_parser("repair", parents=[common], help="repair a mesh into a clean solid",
                       description="Clean, fill, resolve every self-intersection (remove the faces that "
                                   "intersect and fill the holes that leaves) and fill again, until the mesh is "
                                   "closed, manifold, consistently oriented and free of self-intersections. "
                                   "Original vertices never move; only faces that take part in an intersection "
                                   "are removed, and those the report counts (widened holes, pieces left inside "
                                   "another part).")
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output mesh file")
    p.add_argument("--report", metavar="R.json", help="write a JSON report: removed faces, rounds, holes, stages")
    p.add_argument("--keep-borders", action="store_true", help="leave the outer border of each open surface open")
    p.add_argument("--max-rounds", type=_positive_int, default=8, metavar="N",
                   help="rounds of removing and refilling at most (default 8)")
    p.add_argument("--threads", type=_positive_int, metavar="N", help="worker threads (default: all cores)")
    p.add_argument("--strict", action="store_true",
                   help="exit with status 3 when anything is left (a hole, a self-intersection)")
    p.set_defaults(func=cmd_repair)

    p = sub.add_parser("clean", parents=[common], help="clean a mesh (weld, orient, remove illegal parts)",
                       description="Clean a mesh: weld duplicate vertices, remove degenerate and duplicate "
                                   "faces, resolve edges with more than two faces, orient faces consistently, "
                                   "split non-manifold vertices, optionally remove small components.")
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output mesh file")
    p.add_argument("--report", metavar="R.json", help="write a JSON report of what was done")
    p.add_argument("--weld-tolerance", type=float, default=0.0, metavar="D",
                   help="weld vertices closer than D (default 0: identical positions only)")
    p.add_argument("--no-weld", action="store_true", help="do not weld vertices")
    p.add_argument("--min-component-area", type=float, default=None, metavar="R",
                   help="remove components whose area is below R times the largest one's (0..1)")
    p.add_argument("--keep-illegal-edges", action="store_true", help="do not remove faces on edges with >2 faces")
    p.add_argument("--keep-orientation", action="store_true", help="do not flip faces")
    p.add_argument("--keep-unreferenced", action="store_true", help="keep vertices no face uses")
    p.add_argument("--keep-nonmanifold-vertices", action="store_true", help="do not split pinch vertices")
    p.set_defaults(func=cmd_clean)

    p = sub.add_parser("bench", parents=[common], help="benchmark holefill beside its peers",
                       description="Cut disc-shaped holes into the closed shared models, fill them (and the real "
                                   "open models) with holefill and each installed peer (MeshLab, MeshFix, MeshLib, "
                                   "CGAL, VTK, trimesh), and write docs/BENCHMARKS.md with plots: accuracy against "
                                   "the removed surface, failures, breakage, time and scaling.")
    p.add_argument("--quick", action="store_true", help="the small profile of `make bench-quick` (about 3 minutes)")
    p.add_argument("--out", default="docs", metavar="DIR", help="folder for the report and plots (default: docs)")
    p.add_argument("--report-name", default="BENCHMARKS.md", metavar="NAME", help="report file name")
    p.add_argument("--models-dir", metavar="DIR", help="folder of the shared models (default: ../shared/data/models)")
    p.add_argument("--tools", type=_name_list, metavar="A,B,...", help="tools to run (default: all; see the report)")
    p.add_argument("--closed-models", type=_name_list, metavar="A,B,...",
                   help="closed models to cut holes into ('icosphere' is generated)")
    p.add_argument("--open-models", type=_name_list, metavar="A,B,...", help="real open models to fill as they are")
    p.add_argument("--ratios", type=_ratio_list, metavar="P,Q,...",
                   help="missing-area percentages (default 0.5,1,3,5,10,15)")
    p.add_argument("--seeds", type=_positive_int, metavar="N", help="holes per model and ratio")
    p.add_argument("--no-scaling", action="store_true", help="skip the time/memory scaling series")
    p.add_argument("--peer-cache", metavar="FILE.json",
                   help="reuse the peers' cut-hole results kept in FILE (made where missing) and add the new ones; "
                        "holefill's rows are always measured (`make bench` keeps target/bench-cache/peers.json)")
    p.add_argument("--jobs", type=_non_negative_int, metavar="N",
                   help="background processes that cut the holes and measure the fills, at the lowest CPU "
                        "priority beside the timed fills (default: one per core; 0: none)")
    p.add_argument("--command-label", metavar="TEXT", help=argparse.SUPPRESS)
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser("image", parents=[common], help="mesh an object in an image and fill its holes (AFM/EAFM)",
                       description="The planar workflow of the advancing-front paper: trace the object's outer "
                                   "boundary (Canny edges or Otsu threshold, scanline step), take control points "
                                   "(the boundary, marks inside the object, your points), triangulate them "
                                   "(Delaunay constrained by the boundary), find the holes (outlier triangles) and "
                                   "fill them with AFM or EAFM. Writes the mesh at z = 0 (pixel units, y up).")
    p.add_argument("input", metavar="IN", help="image file (PNG, JPEG, TIFF, ...)")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output mesh file (.ply, .obj, .stl, .off)")
    p.add_argument("--figure", metavar="F.png", help="write a PNG figure: points, boundary, holes, new triangles")
    p.add_argument("--report", metavar="R.json", help="write a JSON report (counts, holes, the Table 3 row, times)")
    p.add_argument("--method", default="eafm", choices=["afm", "eafm"], help="fill method (default: eafm)")
    p.add_argument("--canny-low", type=float, metavar="L", help="Canny's low threshold (gradient of the grey image in 0..1)")
    p.add_argument("--canny-high", type=float, metavar="H", help="Canny's high threshold")
    p.add_argument("--sigma", type=float, default=1.0, metavar="S", help="Canny's Gaussian width (default 1)")
    p.add_argument("--boundary", default="canny", choices=["canny", "threshold", "both"],
                   help="what the scanline step scans: Canny edges, the Otsu binarisation, or both (default canny)")
    p.add_argument("--outlier-distance", type=_positive_float, default=2.5, metavar="D",
                   help="remove boundary points farther than D pixels from their neighbours' chord (default 2.5)")
    p.add_argument("--spacing", type=_positive_float, metavar="S",
                   help="distance between boundary points and interior control points in pixels "
                        "(default: the image's larger side / 40)")
    p.add_argument("--duplicate-tolerance", type=float, default=1.0, metavar="T",
                   help="control points closer than T pixels are near-identical and removed (default 1; 0: identical only)")
    p.add_argument("--no-interior-points", action="store_true", help="take no control points from edges inside the object")
    p.add_argument("--points", metavar="P.txt", help="more control points: 'x y' pixel positions (column, row) per line")
    p.add_argument("--boundary-points", metavar="P.txt", help="points to merge into the boundary, same format")
    p.add_argument("--constraint", default="edges", choices=["edges", "centroid"],
                   help="keep the boundary as constraint edges, or delete triangles whose centroid is outside "
                        "(the paper's rule) (default edges)")
    p.add_argument("--holes", default="median", choices=["median", "largest"],
                   help="hole triangles: area above --hole-factor x the median, or the largest (default median)")
    p.add_argument("--hole-factor", type=_positive_float, default=4.0, metavar="K", help="see --holes (default 4)")
    p.add_argument("--hole-region", metavar="P.txt", help="a polygon (same format): its triangles are the hole")
    p.add_argument("--edge-length", type=_positive_float, metavar="L",
                   help="target edge length of the fill in pixels (default: median edge of the mesh)")
    p.set_defaults(func=cmd_image)

    p = sub.add_parser("batch", parents=[common], help="fill, clean or repair many files (local pool or Dask)",
                       description="Run fill, clean or repair on many files: files, folders (recursively) and "
                                   "globs; outputs keep their relative paths under OUTDIR, each with a JSON "
                                   "report; a summary in OUTDIR/batch.json, batch.csv and index.html. A file "
                                   "that fails, times out or kills its worker is a failed row; the exit status "
                                   "is 1 when any file failed.")
    p.add_argument("inputs", nargs="+", metavar="IN", help="mesh files, folders or glob patterns")
    p.add_argument("-o", "--output", metavar="OUTDIR", required=True, help="output folder")
    p.add_argument("--op", default="fill", choices=["fill", "repair", "clean"], help="what to do (default: fill)")
    _add_fill_options(p)
    p.add_argument("--workers", type=_positive_int, metavar="N",
                   help="worker processes, each on one thread (default: one per core)")
    p.add_argument("--scheduler", metavar="local|ADDRESS",
                   help="run on Dask: 'local' starts a LocalCluster, else the address of a scheduler")
    p.add_argument("--resume", action="store_true",
                   help="skip files whose output and report exist and whose input hash matches the report")
    p.add_argument("--timeout", type=_positive_float, metavar="S", help="fail a file that takes longer than S seconds")
    p.add_argument("--no-thumbnails", action="store_true", help="no before/after pictures in index.html")
    p.set_defaults(func=cmd_batch)

    p = sub.add_parser("demo", parents=[common], help="run the demo on a generated mesh",
                       description="Generate a closed shape with several kinds of holes, repair it, and "
                                   "write the meshes, a JSON report and a before/after picture.")
    p.add_argument("outdir", nargs="?", default="out", metavar="OUTDIR", help="output folder (default: out)")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("soak", parents=[common], help="run hostile generated meshes through fill, clean and repair",
                       description="Generate N hostile meshes from a seed (holes, slivers, near-duplicates, extreme "
                                   "scales, degenerate and non-manifold parts, one face, a million faces), run each "
                                   "through fill, clean and repair and check the invariants of every output; exit "
                                   "status 1 when one fails.")
    p.add_argument("count", type=_positive_int, metavar="N", help="number of meshes")
    p.add_argument("--seed", type=int, default=0, help="seed of the generator (default 0)")
    p.add_argument("--start", type=int, default=0, metavar="K", help="number of the first mesh (default 0)")
    p.add_argument("--log", metavar="FILE", help="append one JSON line per failure and progress lines to FILE")
    p.add_argument("--workers", type=_positive_int, metavar="W",
                   help="processes checking meshes side by side (default: one per core)")
    p.set_defaults(func=cmd_soak)
    from .learn.cli import add_commands as add_learn_commands  # `points` and `learn` (torch loaded when run)
    add_learn_commands(sub, common)
    return parser


def cmd_soak(args, console: Console) -> int:
    """``holefill soak N``: :func:`holefill_rs.soak.main` on the parsed options."""
    from . import soak

    argv = [str(args.count), "--seed", str(args.seed), "--start", str(args.start)]
    argv += ["--log", args.log] if args.log else []
    return soak.main(argv + (["--workers", str(args.workers)] if args.workers else []))


def main(argv: Optional[List[str]] = None) -> int:
    """Entry point of the ``holefill`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    console = Console(quiet=args.quiet, verbose=args.verbose)
    if args.max_memory:
        # the readers take the limit from the environment; batch workers inherit it
        os.environ["HOLEFILL_MAX_MEMORY"] = args.max_memory
    try:
        return args.func(args, console)
    except MeshError as exc:
        print(f"holefill: error: {exc}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except KeyboardInterrupt:
        print("holefill: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader of stdout went away (e.g. `| head`); not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as exc:  # noqa: BLE001 - the last line of defence: one line, no traceback
        if args.verbose:
            raise
        print(f"holefill: internal error: {type(exc).__name__}: {exc} (run with -v for details)", file=sys.stderr)
        return EXIT_INTERNAL_ERROR


if __name__ == "__main__":
    sys.exit(main())
