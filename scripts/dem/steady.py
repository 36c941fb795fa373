"""Steady values of a screw run and their standard errors (docs/dem.md, "Steady values").

The window starts once the drive has travelled one drive length and holds whole revolutions only; each
revolution is one batch, and the standard error of the window mean is the standard deviation of the batch
means over the square root of their number (the method of batch means: batches much longer than the
series' correlation time are nearly independent, so no autocorrelation model is needed). A run with fewer
than `min_batches` whole revolutions after one drive length is "not steady" and is not averaged."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Window:
    start: float            # s
    end: float              # s
    batches: int


@dataclass(frozen=True)
class Estimate:
    mean: float
    se: float
    batches: int


def window(t: np.ndarray, travelled: np.ndarray, length: float, period: float, min_batches: int = 3) -> Window | None:
    """The steady window: from the first time `travelled` >= `length` to the end, cut to whole periods."""
    reached = np.nonzero(travelled >= length)[0]
    if len(reached) == 0:
        return None
    start = float(t[reached[0]])
    n = int(math.floor((float(t[-1]) - start) / period + 1e-9))
    if n < min_batches:
        return None
    return Window(start, start + n * period, n)


def batch_means(t: np.ndarray, y: np.ndarray, w: Window) -> np.ndarray:
    """The mean of y over each whole batch of the window (samples with start <= t < end of the batch)."""
    edges = np.linspace(w.start, w.end, w.batches + 1)
    idx = np.searchsorted(edges, t, side="right") - 1
    inside = (idx >= 0) & (idx < w.batches) & (t < w.end)
    sums = np.bincount(idx[inside], weights=y[inside], minlength=w.batches)
    counts = np.bincount(idx[inside], minlength=w.batches)
    if np.any(counts == 0):
        raise ValueError("a batch of the window holds no sample: the series is sampled too coarsely")
    return sums / counts


def estimate(t: np.ndarray, y: np.ndarray, w: Window) -> Estimate:
    b = batch_means(t, y, w)
    se = float(np.std(b, ddof=1) / math.sqrt(len(b))) if len(b) > 1 else math.nan
    return Estimate(float(np.mean(b)), se, len(b))


def trend_per_batch(t: np.ndarray, y: np.ndarray, w: Window) -> tuple[float, float]:
    """Least-squares slope of the batch means against the batch number, and its standard error."""
    b = batch_means(t, y, w)
    k = np.arange(len(b), dtype=float)
    if len(b) < 3:
        return 0.0, math.inf
    kc = k - k.mean()
    slope = float(np.dot(kc, b - b.mean()) / np.dot(kc, kc))
    resid = b - b.mean() - slope * kc
    se = float(math.sqrt(np.dot(resid, resid) / (len(b) - 2) / np.dot(kc, kc)))
    return slope, se
