"""Losses, the training step and the training loop of MU-GAN (Ren et al. 2022, Sec. 2.2
and 3.1): least-squares GAN losses, ``l = alpha * l_gen + beta * l_rec + gamma * l_dis``
with alpha = 0.1, beta = 100, gamma = 0.1, the reconstruction loss summed over the three
scales (optionally each scale's Chamfer distance normalised by its point spacing, see
:func:`reconstruction_loss`), Adam(0.5, 0.9), generator and discriminator updated alternately, the learning rate
halved on a schedule. ``scales=1`` trains the single-scale ablation (SU-GAN: P1 only).
"""

from __future__ import annotations

import csv
import json
import pickle
import time
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Iterator, List, Optional

import numpy as np
import torch

from ..errors import MeshError
from .data import PatchSet, training_batch
from .model import Discriminator, Generator, NetworkConfig


def chamfer_distance(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Symmetric Chamfer distance per batch item: the mean squared distance from each point
    of ``a`` (B, n, 3) to ``b`` (B, m, 3) plus the mean the other way round."""
    d = torch.cdist(a, b).square()
    return d.min(2).values.mean(1) + d.min(1).values.mean(1)


#: how :func:`reconstruction_loss` weighs the scales: ``sum`` (the paper's plain sum),
#: ``spacing`` (each scale normalised by its squared point spacing) or ``finest`` (the
#: finest scale weighted up: the spacing weight squared)
SCALE_WEIGHTINGS = ("sum", "spacing", "finest")
#: per weighting, the exponent of ``len(truth) / len(finest truth)`` that multiplies a scale's Chamfer distance
_WEIGHT_EXPONENT = {"sum": 0, "spacing": 1, "finest": 2}


def reconstruction_loss(outputs, truths, weighting: str = "sum") -> torch.Tensor:
    """The reconstruction loss: the scales' Chamfer distances (batch means) summed. With
    ``weighting="spacing"`` each is first divided by its ground truth's expected squared
    point spacing relative to the finest scale's, i.e. multiplied by ``len(truth) /
    len(finest truth)``: on a surface the squared spacing of ``m`` points grows as ``1 / m``,
    so in the plain sum the sparser scales' distances (about 2 and 4 times the finest's for
    N/2 and N/4 points) dominate and the finest scale - the one a completion returns - gets
    the least of the training. ``weighting="finest"`` squares that multiplier (1, 1/4, 1/16),
    so the finest scale has the largest say and the coarser ones a diminishing one. With one
    scale (SU-GAN) all are its plain Chamfer distance."""
    if weighting not in SCALE_WEIGHTINGS:
        raise MeshError(f"unknown scale weighting '{weighting}' (one of {', '.join(SCALE_WEIGHTINGS)})")
    finest = truths[0].shape[1]
    exponent = _WEIGHT_EXPONENT[weighting]
    return sum(chamfer_distance(o, g).mean() * (g.shape[1] / finest) ** exponent for o, g in zip(outputs, truths))


@dataclass
class TrainConfig:
    """Everything that decides a training run (stored in the checkpoint)."""

    patch_points: int = 512       # N of the training patches (inputs N/2, N/4, N/8)
    scales: int = 3               # 3: MU-GAN; 1: SU-GAN (P1 only)
    scale_weighting: str = "sum"  # how the scales' Chamfer distances are summed (SCALE_WEIGHTINGS)
    init: str = ""                # a checkpoint whose weights the run starts from ("": fresh weights)
    batch_size: int = 16
    iterations: int = 3000
    learning_rate: float = 1e-4
    lr_halving_every: int = 1000  # iterations between halvings of the learning rate
    min_learning_rate: float = 1e-6
    alpha: float = 0.1            # weight of the generator's adversarial loss
    beta: float = 100.0           # weight of the reconstruction loss
    gamma: float = 0.1            # weight of the discriminator's loss
    seed: int = 0
    log_every: int = 50


@dataclass
class Model:
    """A trained (or training) MU-GAN: networks, configurations and the run's record."""

    generator: Generator
    discriminator: Discriminator
    network: NetworkConfig
    train: TrainConfig
    record: dict = field(default_factory=dict)

    @property
    def input_points(self) -> int:
        """The largest input size the generator was trained on (P1 of a training patch)."""
        return self.train.patch_points // 2

    def save(self, path) -> None:
        """Writes the checkpoint (weights, configurations, record) to ``path`` atomically."""
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp")
        torch.save({
            "format": "holefill-mugan-1",
            "network": self.network.to_dict(),
            "train": asdict(self.train),
            "record": self.record,
            "generator": self.generator.state_dict(),
            "discriminator": self.discriminator.state_dict(),
        }, tmp)
        tmp.replace(path)


def new_model(network: NetworkConfig = NetworkConfig(), train: TrainConfig = TrainConfig()) -> Model:
    """Fresh networks, initialised from ``train.seed``."""
    torch.manual_seed(train.seed)
    return Model(Generator(network), Discriminator(network), network, train)


def start_from(model: Model, path) -> Model:
    """``model`` with the generator and discriminator weights of the checkpoint ``path``
    (fine-tuning: e.g. MU-GAN's three scales trained on from SU-GAN's weights); its network
    must be the same and its patches of the same size, else :class:`MeshError`."""
    source = load_model(path)
    if source.network != model.network or source.train.patch_points != model.train.patch_points:
        raise MeshError(f"cannot start from '{path}': its network or patch size differs from this run's")
    model.generator.load_state_dict(source.generator.state_dict())
    model.discriminator.load_state_dict(source.discriminator.state_dict())
    return model


def load_model(path) -> Model:
    """Reads a checkpoint written by :meth:`Model.save`; a file that is not one raises
    :class:`MeshError`."""
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except (OSError, RuntimeError, EOFError, ValueError, pickle.UnpicklingError) as exc:
        raise MeshError(f"cannot read model '{path}': {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
    if not isinstance(state, dict) or state.get("format") != "holefill-mugan-1":
        raise MeshError(f"'{path}' is not a holefill completion model")
    network = NetworkConfig(**state["network"])
    model = Model(Generator(network), Discriminator(network), network, TrainConfig(**state["train"]), state["record"])
    model.generator.load_state_dict(state["generator"])
    model.discriminator.load_state_dict(state["discriminator"])
    model.generator.eval()
    model.discriminator.eval()
    return model


@contextmanager
def running_statistics_kept(network: torch.nn.Module) -> Iterator[None]:
    """Within it the batch norms of ``network`` still normalise by the batch's statistics
    in training mode but leave their running statistics (those used in evaluation) as
    they are (momentum 0)."""
    norms = [m for m in network.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]
    momenta = [m.momentum for m in norms]
    for m in norms:
        m.momentum = 0.0
    try:
        yield
    finally:
        for m, momentum in zip(norms, momenta):
            m.momentum = momentum


class Trainer:
    """Alternating generator/discriminator updates on a :class:`PatchSet`.

    The generator's batch-norm running statistics are those of P1 alone: a completion
    feeds the generator P1-sized inputs only, and the coarser scales' features have other
    statistics (their points are sparser), so running statistics averaged over all three
    scales normalise P1 wrongly in evaluation (docs/LEARNED.md, "Batch-norm statistics").
    In training mode every scale is still normalised by its own batch's statistics."""

    def __init__(self, model: Model, patches: PatchSet):
        if patches.complete.shape[1] != model.train.patch_points:
            raise MeshError(f"patches have {patches.complete.shape[1]} points, the model trains on "
                            f"{model.train.patch_points}")
        self.model, self.patches = model, patches
        t = model.train
        self.rng = np.random.default_rng(t.seed)
        self.opt_g = torch.optim.Adam(model.generator.parameters(), lr=t.learning_rate, betas=(0.5, 0.9))
        self.opt_d = torch.optim.Adam(model.discriminator.parameters(), lr=t.learning_rate, betas=(0.5, 0.9))
        self.iteration = 0

    def learning_rate(self) -> float:
        """The learning rate at the current iteration: the initial one halved every ``lr_halving_every`` iterations, never below ``min_learning_rate``."""
        t = self.model.train
        return max(t.learning_rate * 0.5 ** (self.iteration // t.lr_halving_every), t.min_learning_rate)

    def step(self, index: Optional[np.ndarray] = None) -> dict:
        """One generator and one discriminator update on the patches ``index`` (a random
        batch by default); returns the losses before the update."""
        m, t = self.model, self.model.train
        if index is None:
            index = self.rng.choice(len(self.patches.complete), t.batch_size, replace=len(self.patches.complete) < t.batch_size)
        inputs, truths = training_batch(self.patches, index, self.rng)
        device = next(m.generator.parameters()).device
        inputs = [torch.from_numpy(x).to(device) for x in inputs[: t.scales]]
        truths = [torch.from_numpy(x).to(device) for x in truths[: t.scales]]
        for opt in (self.opt_g, self.opt_d):
            for group in opt.param_groups:
                group["lr"] = self.learning_rate()
        m.generator.train()
        m.discriminator.train()
        outputs = [m.generator(inputs[0])]
        with running_statistics_kept(m.generator):
            outputs += [m.generator(x) for x in inputs[1:]]
        rec = reconstruction_loss(outputs, truths, t.scale_weighting)
        gen = sum(0.5 * (m.discriminator(o) - 1).square().mean() for o in outputs)
        self.opt_g.zero_grad()
        (t.alpha * gen + t.beta * rec).backward()
        self.opt_g.step()
        dis = sum(0.5 * (m.discriminator(o.detach()).square().mean() + (m.discriminator(g) - 1).square().mean())
                  for o, g in zip(outputs, truths))
        self.opt_d.zero_grad()
        (t.gamma * dis).backward()
        self.opt_d.step()
        self.iteration += 1
        rec, gen, dis = rec.item(), gen.item(), dis.item()
        return {"rec": rec, "gen": gen, "dis": dis, "total": t.alpha * gen + t.beta * rec + t.gamma * dis}

    @torch.no_grad()
    def validation_losses(self, index: np.ndarray, seed: int = 12345) -> dict:
        """On the patches ``index`` with fixed random inputs, in evaluation mode: the
        reconstruction loss over the trained scales (``val_rec``) and the finest scale's
        Chamfer distance alone (``val_p1``, comparable between MU-GAN and SU-GAN)."""
        m = self.model
        m.generator.eval()
        device = next(m.generator.parameters()).device
        inputs, truths = training_batch(self.patches, index, np.random.default_rng(seed))
        outputs = [m.generator(torch.from_numpy(x).to(device)) for x in inputs[: m.train.scales]]
        truths = [torch.from_numpy(g).to(device) for g in truths[: m.train.scales]]
        return {"val_rec": float(reconstruction_loss(outputs, truths, m.train.scale_weighting)),
                "val_p1": float(chamfer_distance(outputs[0], truths[0]).mean())}


def train_model(model: Model, patches: PatchSet, validation: Optional[PatchSet] = None, curve_path: Optional[Path] = None,
          progress: Optional[Callable[[str], None]] = None, checkpoint: Optional[Path] = None) -> Model:
    """Trains ``model`` for ``model.train.iterations`` iterations and fills ``model.record``
    (minutes, iterations, the loss curve). With ``checkpoint`` the model is saved at every
    log line, so that a stopped run leaves its latest weights."""
    t = model.train
    torch.manual_seed(t.seed)
    trainer = Trainer(model, patches)
    val_trainer = Trainer(model, validation) if validation is not None else None
    val_index = np.arange(min(len(validation.complete), 64)) if validation is not None else None
    curve: List[dict] = []
    start = time.perf_counter()
    sums = {"rec": 0.0, "gen": 0.0, "dis": 0.0, "total": 0.0}
    for it in range(1, t.iterations + 1):
        losses = trainer.step()
        for k in sums:
            sums[k] += losses[k]
        if it % t.log_every == 0 or it == t.iterations:
            count = it - (curve[-1]["iteration"] if curve else 0)
            row = {"iteration": it, "minutes": (time.perf_counter() - start) / 60, "lr": trainer.learning_rate(),
                   **{k: v / count for k, v in sums.items()}}
            if val_trainer is not None:
                row.update(val_trainer.validation_losses(val_index))
            curve.append(row)
            sums = {k: 0.0 for k in sums}
            model.record.update(minutes=row["minutes"], iterations=it, curve=curve)
            if curve_path is not None:
                _write_curve(curve_path, curve)
            if checkpoint is not None:
                model.save(checkpoint)
            if progress is not None:
                progress(json.dumps({k: (round(v, 6) if isinstance(v, float) else v) for k, v in row.items()}))
    model.generator.eval()
    model.discriminator.eval()
    return model


def _write_curve(path: Path, curve: List[dict]) -> None:
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(curve[-1]))
        writer.writeheader()
        writer.writerows(curve)
