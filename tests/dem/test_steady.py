"""The steady-window and batch-means estimator of the DEM rig on synthetic series with a known mean and a
known autocorrelation (AR(1)): the window is cut to whole periods after one drive length, the mean is
unbiased, and the batch-means standard error matches the spread of the mean over many realisations, where
the naive i.i.d. standard error is several times too small."""
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts" / "dem"))
import steady  # noqa: E402


def ar1(n, phi, sigma, rng):
    e = rng.normal(0.0, sigma, n)
    y = np.empty(n)
    y[0] = e[0] / math.sqrt(1 - phi * phi)
    for k in range(1, n):
        y[k] = phi * y[k - 1] + e[k]
    return y


def test_window_starts_after_one_drive_length_and_holds_whole_periods():
    t = np.arange(0, 2.0, 0.001)
    travelled = 0.1 * t                       # 0.1 m/s
    w = steady.window(t, travelled, length=0.05, period=0.25)
    assert w.start == pytest.approx(0.5, abs=1e-9)
    assert w.batches == 5                     # (1.999 - 0.5) / 0.25 = 5.996 -> 5 whole periods
    assert w.end == pytest.approx(1.75)
    assert steady.window(t, travelled, length=0.5, period=0.25) is None            # never travels it
    assert steady.window(t, travelled, length=0.15, period=0.25, min_batches=3) is None   # 2 periods left


def test_batch_means_recover_a_known_mean_and_its_standard_error_under_autocorrelation():
    rng = np.random.default_rng(7)
    phi, sigma, mu = 0.95, 1.0, 3.0           # correlation time ~ 20 samples; batches of 400 samples
    n, period_samples, batches = 8000, 400, 20
    t = np.arange(n, dtype=float)
    w = steady.Window(0.0, float(n), batches)
    means, ses, naive = [], [], []
    for _ in range(300):
        y = mu + ar1(n, phi, sigma, rng)
        est = steady.estimate(t, y, w)
        means.append(est.mean)
        ses.append(est.se)
        naive.append(np.std(y, ddof=1) / math.sqrt(n))
    spread = np.std(means, ddof=1)
    # the true standard error of the mean of an AR(1) series: sigma/(1-phi)/sqrt(n) for long series
    true_se = sigma / (1 - phi) / math.sqrt(n)
    assert np.mean(means) == pytest.approx(mu, abs=4 * spread / math.sqrt(300))
    assert spread == pytest.approx(true_se, rel=0.15)
    assert np.mean(ses) == pytest.approx(true_se, rel=0.15)     # batch means: right to ~10 %
    assert np.mean(naive) < 0.4 * true_se                      # the i.i.d. formula would claim 3x too much


def test_trend_detects_a_drift_and_not_a_stationary_series():
    rng = np.random.default_rng(3)
    t = np.arange(6000, dtype=float)
    w = steady.Window(0.0, 6000.0, 10)
    flat = 1.0 + 0.1 * rng.normal(size=6000)
    drift = flat + 0.002 * t / 600 * 100       # rises by 0.2 per batch
    s_flat, e_flat = steady.trend_per_batch(t, flat, w)
    s_drift, e_drift = steady.trend_per_batch(t, drift, w)
    assert abs(s_flat) < 4 * e_flat
    assert s_drift == pytest.approx(0.2, rel=0.05)
    assert s_drift > 10 * e_drift


def test_a_batch_without_samples_is_an_error_not_a_nan():
    t = np.array([0.0, 0.1, 0.9])
    with pytest.raises(ValueError, match="too coarsely"):
        steady.batch_means(t, t, steady.Window(0.0, 1.0, 4))
