"""Multi-scale detail recovery on surfaces by Empirical Mode Decomposition (Wang, Hu, Zhang,
Guo, Qin & Hao, "Multi-scale geometry detail recovery on surfaces via Empirical Mode
Decomposition", CAD/Graphics 2017).

>>> from holefill_rs import detail
>>> d = detail.emd(mesh)                        # doctest: +SKIP  (IMFs and residue of f = n·δ)
>>> h = detail.hks(mesh)                        # doctest: +SKIP  (heat kernel signature)
>>> detailed, reports = detail.recover_detail(mesh, region_mask)  # doctest: +SKIP

The stages, one module each: :mod:`.signal` (``f = n · δ``), :mod:`.emd`, :mod:`.hks`,
:mod:`.search` (patch descriptors, KD-tree search, alignment), :mod:`.transfer`,
:mod:`.reconstruct` (eq. 11), :mod:`.recover` (the pipeline), :mod:`.figure`.
"""

from .emd import EMDResult, emd
from .hks import HKS, hks
from .recover import recover_detail
from .signal import mean_curvature_density, mean_curvature_signal

__all__ = ["EMDResult", "HKS", "emd", "hks", "mean_curvature_density", "mean_curvature_signal", "recover_detail"]
