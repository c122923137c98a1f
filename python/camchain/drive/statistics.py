"""Headline figures of a chain run that converge, and ensembles of runs.

Impact-driven chain runs are chaotic: the single largest tension of a run is
an extreme of a few impacts and does not converge as the step is refined. The
peak figure used instead is the *mean of per-revolution maxima*: in every
whole crank revolution, the largest tension any joint in the span carries;
averaged over the revolutions, with its standard error. A convergence claim
compares these over an ensemble of perturbed runs (mean and standard error),
never one pair, and is an equivalence test (`equivalence`): the confidence
interval of the difference lies inside a stated tolerance. ("No difference
detected" would pass any small, noisy ensemble.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Estimate:
    """A mean with its standard error and the number of values behind it."""

    mean: float
    se: float
    n: int

    def as_dict(self, unit: str = "") -> dict:
        suffix = f"_{unit}" if unit else ""
        return {f"mean{suffix}": self.mean, f"se{suffix}": self.se, "n": self.n}


def mean_and_se(values) -> Estimate:
    """Mean and standard error (sample std, ddof 1, over sqrt n) of finite values."""
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    if v.size == 0:
        return Estimate(math.nan, math.nan, 0)
    se = float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else math.nan
    return Estimate(float(v.mean()), se, int(v.size))


def per_revolution_maxima(values, time, period: float, start: float | None = None) -> np.ndarray:
    """Largest value in each whole window of length `period` from `start`
    (default: one sample spacing before the first sample, as each sample
    closes the interval it averages); a partial last window is dropped.
    `values` is (time,) or (time, k): the maximum is over every column too."""
    t = np.asarray(time, dtype=float)
    v = np.asarray(values, dtype=float)
    if v.ndim == 1:
        v = v[:, None]
    if not period > 0 or t.size == 0:
        raise ValueError(f"period = {period} s must be > 0 and the series non-empty")
    dt = (t[-1] - t[0]) / max(t.size - 1, 1)
    t0 = t[0] - dt if start is None else start
    # A window is whole when it holds samples up to its end (within half a sample).
    n_windows = int(math.floor((t[-1] - t0 + 0.5 * dt) / period + 1e-9))
    # Sample k closes the interval (t_k - dt, t_k]: it belongs to the window of its middle.
    index = np.floor((t - 0.5 * dt - t0) / period + 1e-9).astype(int)
    out = np.full(n_windows, np.nan)
    row_max = np.nanmax(np.where(np.isfinite(v), v, -np.inf), axis=1)
    for k in range(n_windows):
        sel = row_max[index == k]
        if sel.size:
            out[k] = sel.max()
    out[~np.isfinite(out)] = np.nan
    return out


def mean_of_revolution_maxima(values, time, period: float, start: float | None = None) -> Estimate:
    """The converging peak figure: mean (and SE) of the per-revolution maxima."""
    return mean_and_se(per_revolution_maxima(values, time, period, start))


def masked(values, mask) -> np.ndarray:
    """`values` where `mask` holds, NaN elsewhere (e.g. tension of the joints in a span)."""
    v = np.asarray(values, dtype=float)
    return np.where(np.asarray(mask, dtype=bool), v, np.nan)


def rms(values) -> float:
    """Root mean square of the finite values."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return float(np.sqrt(np.mean(v**2))) if v.size else math.nan


def difference(a: Estimate, b: Estimate) -> tuple[float, float]:
    """b - a and its standard error (independent ensembles)."""
    return b.mean - a.mean, math.hypot(a.se, b.se)


@dataclass(frozen=True)
class Equivalence:
    """Relative difference (b - a) / a of two ensemble means, its confidence
    interval and the tolerance it was held to."""

    change: float
    low: float
    high: float
    tolerance: float

    @property
    def holds(self) -> bool:
        """The whole confidence interval lies within +-tolerance."""
        return -self.tolerance <= self.low and self.high <= self.tolerance

    def __str__(self) -> str:
        verdict = "within" if self.holds else "NOT within"
        return (
            f"{100 * self.change:+.2f} % (CI {100 * self.low:+.2f} .. {100 * self.high:+.2f} %) "
            f"{verdict} +-{100 * self.tolerance:g} %"
        )


def equivalence(
    reference, other, tolerance: float, paired: bool = False, confidence: float = 0.95
) -> Equivalence:
    """Equivalence test of two ensembles of per-run values: is the mean of
    `other` within a relative `tolerance` of the mean of `reference`? The
    `confidence` interval of (mean b - mean a) / mean a is the difference +- t SE,
    t the Student quantile (with 4-6 runs 2.3-2.6, not 2); it holds if the
    interval lies inside +-tolerance. Unlike 'difference within 2 SE', a small
    or noisy ensemble fails: its interval is wide.

    `paired`: run k of both ensembles shares its perturbation (e.g. the same
    crank speed at two steps), so the per-pair differences are used (a pair
    with a missing value dropped, from the reference mean too) and what
    the pair shares cancels; otherwise the ensembles are independent (Welch:
    SE from both, Welch-Satterthwaite degrees of freedom)."""
    from scipy.stats import t as student

    a, b = mean_and_se(reference), mean_and_se(other)
    if not (a.n > 1 and b.n > 1 and a.mean != 0 and tolerance > 0):
        raise ValueError(
            f"equivalence needs two ensembles of >= 2 runs, a non-zero reference and "
            f"tolerance > 0 (got n = {a.n}, {b.n}, reference {a.mean}, tolerance {tolerance})"
        )
    if paired:
        ra, rb = np.asarray(reference, dtype=float), np.asarray(other, dtype=float)
        if ra.shape != rb.shape:
            raise ValueError(f"paired ensembles differ in size: {ra.shape} and {rb.shape}")
        complete = np.isfinite(ra) & np.isfinite(rb)
        pairs = mean_and_se(rb[complete] - ra[complete])
        d, se, dof = pairs.mean, pairs.se, pairs.n - 1
        # The scale of the same pairs as the differences.
        a = mean_and_se(ra[complete])
    else:
        d, se = difference(a, b)
        va, vb = a.se**2, b.se**2
        dof = (va + vb) ** 2 / (va**2 / (a.n - 1) + vb**2 / (b.n - 1)) if se > 0 else math.inf
    half = float(student.ppf(0.5 + confidence / 2, dof)) * se
    scale = abs(a.mean)
    return Equivalence(d / scale, (d - half) / scale, (d + half) / scale, tolerance)
