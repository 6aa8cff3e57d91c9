"""What one benchmark run measures: the models, the missing-area ratios, the seeds and the
sizes of the scaling series (:data:`FULL` for ``make bench``, :data:`QUICK` for ``--quick``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence




CLOSED_MODELS = ("spot", "cow", "homer", "fandisk", "rocker-arm", "armadillo", "stanford-bunny-closed",
                 "stanford-bunny-closed-x4", "stanford-bunny-closed-noisy", "armadillo-x4", "armadillo-noisy")
OPEN_MODELS = ("stanford-bunny", "alligator", "woody", "teapot", "suzanne", "beetle")
RATIOS = (0.005, 0.01, 0.03, 0.05, 0.10, 0.15)
GENERATED_MODELS = ("icosphere",)


@dataclass
class Profile:
    """What one run measures."""

    closed_models: Sequence[str] = CLOSED_MODELS
    open_models: Sequence[str] = OPEN_MODELS
    ratios: Sequence[float] = RATIOS
    seeds: int = 5
    n_samples: int = 2048
    emd_samples: int = 1024
    repeats_open: int = 3
    # untimed calls on each real scan before the timed ones (the first is recorded apart)
    warmups_open: int = 3
    timeout_s: float = 120.0
    scaling: bool = True
    boundary_sizes: Sequence[int] = (100, 200, 500, 1000, 2000, 5000, 10000, 20000)
    mesh_sizes: Sequence[int] = (10_000, 30_000, 100_000, 300_000, 1_000_000, 2_000_000, 5_000_000)
    scaling_cap_s: float = 20.0
    scaling_peers: int = 3
    # the 5,000,000-face mesh of bench/scale.py (fill time, peak memory, end to end)
    scale: bool = True


FULL = Profile()
QUICK = Profile(closed_models=("spot", "fandisk", "armadillo-noisy"), open_models=("woody", "stanford-bunny"), seeds=1,
                n_samples=1024, emd_samples=512, repeats_open=1, warmups_open=1, timeout_s=60.0,
                boundary_sizes=(100, 300, 1000, 3000), mesh_sizes=(10_000, 100_000, 300_000),
                scaling_cap_s=3.0, scaling_peers=2, scale=False)
