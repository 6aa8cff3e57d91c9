"""The ``holefill points`` and ``holefill learn train`` commands (added to the main parser
by :func:`add_commands`; torch is imported only when one of them runs)."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from ..errors import MeshError

#: the shipped model's recipe (`make train`): closed shared models used for training; spot
#: and fandisk are held out for the evaluation
TRAIN_MODELS = ("cow", "homer", "rocker-arm", "armadillo")


def _learn():
    """The learn package, or a one-line error without torch."""
    try:
        import torch  # noqa: F401
    except ModuleNotFoundError:
        raise MeshError('learned completion needs PyTorch: pip install "holefill[learn]"') from None
    from .. import learn

    return learn


def add_commands(sub, common: argparse.ArgumentParser) -> None:
    """Adds ``points`` and ``learn`` to the subparsers ``sub`` of the main parser."""
    p = sub.add_parser("points", parents=[common], help="fill the holes of a point cloud (learned, MU-GAN)",
                       description="Find the holes of a point cloud (rims of empty regions), complete the "
                                   "patch around each with the learned model and add the points that fall "
                                   "into the hole. The input points are written unchanged, first.")
    p.add_argument("input", metavar="IN", help="point cloud (PLY, OBJ, OFF: the vertices are used)")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output point cloud (PLY)")
    p.add_argument("--report", metavar="R.json", help="write a JSON report: per hole rim, size, added points")
    p.add_argument("--model", metavar="M.pt", help="a model from `holefill learn train` (default: the shipped one)")
    p.add_argument("--patch-points", type=int, default=2048, metavar="N", help="points of a patch (default 2048)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random input subsets (default 0)")
    p.set_defaults(func=cmd_points)

    p = sub.add_parser("learn", parents=[common], help="train the learned completion model",
                       description="Train MU-GAN on patches with holes made from closed meshes.")
    learn_sub = p.add_subparsers(dest="learn_command", metavar="SUBCOMMAND")
    learn_sub.required = True
    t = learn_sub.add_parser("train", parents=[common], help="train a model on the meshes of a folder",
                             description="Make patches with holes (3-15 %% missing) from the closed meshes in "
                                         "DIR and from generated shapes, and train MU-GAN on them. Defaults "
                                         "are the recipe of the shipped model (`make train`).")
    t.add_argument("--data", metavar="DIR", required=True, help="folder of closed meshes (OBJ, PLY, STL, OFF)")
    t.add_argument("--out", metavar="MODEL.pt", required=True, help="where to write the model")
    t.add_argument("--models", metavar="A,B,...", default=",".join(TRAIN_MODELS),
                   help=f"the meshes of DIR to train on, by file stem (default {','.join(TRAIN_MODELS)}; "
                        "'all' for every mesh in DIR)")
    t.add_argument("--generated", type=int, default=36, metavar="K", help="generated shapes added (default 36)")
    t.add_argument("--patches", type=int, default=150, metavar="P", help="patches per mesh (default 150)")
    t.add_argument("--patches-generated", type=int, default=20, metavar="P",
                   help="patches per generated shape (default 20)")
    t.add_argument("--points", type=int, default=256, metavar="N",
                   help="points of a training patch (default 256; the paper uses 2048)")
    t.add_argument("--iterations", type=int, default=1500)
    t.add_argument("--batch-size", type=int, default=8)
    t.add_argument("--lr", type=float, default=1e-3, help="initial learning rate (default 1e-3)")
    t.add_argument("--lr-halving-every", type=int, default=500, metavar="I")
    t.add_argument("--scales", type=int, choices=[1, 3], default=3, help="3: MU-GAN (default); 1: SU-GAN (P1 only)")
    t.add_argument("--scale-weighting", choices=["sum", "spacing", "finest"], default="sum",
                   help="the reconstruction loss over the scales: the paper's plain sum (default), each "
                        "scale's Chamfer distance normalised by its squared point spacing, or 'finest': "
                        "that normalisation squared (the finest scale weighted up)")
    t.add_argument("--init", metavar="MODEL.pt", default="",
                   help="start from this model's weights (same network and --points), e.g. MU-GAN from SU-GAN's")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--device", default="auto", help="torch device (default: cuda where torch sees one, else cpu)")
    t.add_argument("--threads", type=int, default=1, help="CPU threads for torch (default 1)")
    t.add_argument("--curve", metavar="CURVE.csv", help="write the loss curve as CSV")
    t.set_defaults(func=cmd_train)


def cmd_points(args, console) -> int:
    """``holefill points IN -o OUT [--report R.json]``."""
    from ..io import check_output_path, write_json
    from .cloud import load_points, save_points

    learn = _learn()
    check_output_path(args.output)
    model = learn.load_model(args.model) if args.model else None
    with console.stage("reading", 1, 3):
        points = load_points(args.input)
    with console.stage("completing", 2, 3):
        filled, report = learn.fill_point_cloud(points, model, patch_points=args.patch_points, seed=args.seed)
    with console.stage("writing", 3, 3):
        save_points(args.output, filled)
        if args.report:
            write_json(args.report, {"input": str(args.input), "output": str(args.output), **report.to_dict()})
    filled_holes = sum(h.status == "filled" for h in report.holes)
    console.info(f"{args.input}: {len(report.holes)} hole(s), {filled_holes} filled; {report.input_points} -> "
                 f"{report.output_points} points; wrote {args.output}")
    for h in report.holes:
        if h.status != "filled":
            console.info(f"  hole {h.index} ({h.rim_points} rim points) left open: {h.reason}")
    return 0


def cmd_train(args, console) -> int:
    """``holefill learn train --data DIR --out MODEL.pt [...]``."""
    learn = _learn()
    import torch

    from .data import mesh_files, training_and_validation

    for name in ("points", "iterations", "batch_size", "patches", "lr_halving_every", "threads"):
        if getattr(args, name) <= 0:
            raise MeshError(f"--{name.replace('_', '-')} must be positive")
    if args.points % 8 or args.points < 128:
        raise MeshError("--points must be a multiple of 8 and at least 128")
    torch.set_num_threads(args.threads)
    device = args.device if args.device != "auto" else ("cuda" if torch.cuda.is_available() else "cpu")
    only = () if args.models == "all" else tuple(m for m in args.models.split(",") if m)
    files = mesh_files(Path(args.data), only)
    start = time.perf_counter()
    with console.stage("making patches", 1, 2):
        training, validation, shapes = training_and_validation(files, args.generated, args.patches,
                                                               args.patches_generated, args.points, args.seed)
    data_minutes = (time.perf_counter() - start) / 60
    config = learn.TrainConfig(patch_points=args.points, scales=args.scales, scale_weighting=args.scale_weighting,
                               init=args.init, batch_size=args.batch_size,
                               iterations=args.iterations, learning_rate=args.lr,
                               lr_halving_every=args.lr_halving_every, seed=args.seed)
    model = learn.new_model(learn.NetworkConfig(), config)
    if args.init:
        learn.start_from(model, args.init)
    model.record["data"] = {"folder": str(args.data), "models": [p.stem for p in files], "generated": args.generated,
                            "patches": len(training.complete), "validation_patches": len(validation.complete),
                            "minutes_making_patches": data_minutes, "device": device, "threads": args.threads}
    model.generator.to(device)
    model.discriminator.to(device)
    console.info(f"{len(training.complete)} training and {len(validation.complete)} validation patches of "
                 f"{args.points} points from {len(files)} mesh(es) and {shapes} generated shape(s); "
                 f"training {'MU-GAN' if args.scales == 3 else 'SU-GAN'} on {device}")
    with console.stage("training", 2, 2):
        learn.train_model(model, training, validation, curve_path=Path(args.curve) if args.curve else None,
                    progress=console.info, checkpoint=Path(args.out))
    model.save(args.out)
    console.info(f"trained {args.iterations} iterations in {model.record['minutes']:.1f} min; wrote {args.out}")
    print(json.dumps({"out": str(args.out), "minutes": model.record["minutes"]}))
    return 0
