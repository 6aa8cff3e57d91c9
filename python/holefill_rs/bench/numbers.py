"""How the benchmark's report writes numbers (percentages, milliseconds, significant digits)
and the two statistics it uses (medians that skip missing values, fitted growth exponents).
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np


def pct(ratio: float) -> str:
    """A missing-area ratio as a percentage, with a decimal only where it has one."""
    return f"{ratio:.1%}" if round(ratio * 1000) % 10 else f"{ratio:.0%}"


def chamfer_e3(x: dict) -> float:
    """A row's Chamfer distance in 1e-3 of the model's bounding-box diagonal."""
    return x["chamfer"] / x["diagonal"] * 1e3




def fmt(x, digits: int = 3, scale: float = 1.0) -> str:
    """``x * scale`` with ``digits`` significant digits (no decimals from 100 on); ``–`` for
    none or a non-finite value."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    x = x * scale
    if abs(x) >= 100:
        return f"{x:.0f}"
    return f"{x:.{digits}g}"


def median(values) -> Optional[float]:
    """The median of the finite values, ``None`` when there are none."""
    vals = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.median(vals)) if vals else None


def ms(seconds: Optional[float]) -> str:
    """Seconds as milliseconds with two or three significant digits; ``–`` for none."""
    if seconds is None:
        return "–"
    millis = seconds * 1e3
    return f"{millis:.0f}" if millis >= 100 else (f"{millis:.1f}" if millis >= 1 else f"{millis:.2f}")




def fit_exponent(xs: Sequence[float], ys: Sequence[float]) -> Optional[float]:
    """The slope of the least-squares line through ``(log x, log y)``: ``k`` where ``y`` grows
    like ``x**k``; ``None`` with fewer than two positive points."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y and y > 0]
    if len(pts) < 2:
        return None
    x, y = np.array(pts).T
    return float(np.polyfit(x, y, 1)[0])
