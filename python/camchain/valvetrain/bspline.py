"""Clamped B-spline lift over the valve event: the far more flexible law of the
``--bound`` study (DESIGN.md 3.5).

Same interface as ``BezierLift`` (``basis``, ``sample``, ``peak``, ``with_control_points``)
so the analysis and the optimiser take either. With clamped knots the first and
last four coefficients zero give zero lift, velocity, acceleration and jerk at the
event ends, as for the Bezier. A spline of the Bezier's degree on uniform knots
contains that Bezier exactly, so a bound started from the design can only improve it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.interpolate import BSpline

from camchain.valvetrain.lift import TWO_PI, LiftSamples, bernstein


def clamped_knots(degree: int, n_control: int) -> np.ndarray:
    """Uniform clamped knot vector on [0, 1] for ``n_control`` coefficients."""
    spans = n_control - degree
    if spans < 1:
        raise ValueError(f"{n_control} control points are too few for degree {degree}")
    inner = np.linspace(0.0, 1.0, spans + 1)
    return np.concatenate([np.zeros(degree), inner, np.ones(degree)])


def _derivative_matrix(knots: np.ndarray, degree: int) -> np.ndarray:
    """D with ``c' = D c``: coefficients of the derivative spline (degree - 1)."""
    n = len(knots) - degree - 1
    d = np.zeros((n - 1, n))
    for i in range(n - 1):
        width = knots[i + degree + 1] - knots[i + 1]
        d[i, i] = -degree / width
        d[i, i + 1] = degree / width
    return d


def spline_basis(knots: np.ndarray, degree: int, u: np.ndarray, order: int) -> np.ndarray:
    """Matrix M with ``d^k s/du^k = M @ c`` on ``u`` in [0, 1], exact (no differencing)."""
    chain = np.eye(len(knots) - degree - 1)
    t, k = knots, degree
    for _ in range(order):
        chain = _derivative_matrix(t, k) @ chain
        t, k = t[1:-1], k - 1
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    return BSpline.design_matrix(u, t, k, extrapolate=False).toarray() @ chain


@dataclass(frozen=True)
class BSplineLift:
    """A B-spline lift placed on the cam; ``control_points`` in metres."""

    control_points: np.ndarray
    start: float  # cam rad
    duration: float  # cam rad
    spline_degree: int

    @property
    def degree(self) -> int:
        return self.spline_degree

    @cached_property
    def knots(self) -> np.ndarray:
        return clamped_knots(self.spline_degree, len(self.control_points))

    def event_parameter(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u = np.mod(np.asarray(theta, dtype=float) - self.start, TWO_PI) / self.duration
        return u, u <= 1.0

    def basis(self, theta: np.ndarray) -> tuple[np.ndarray, ...]:
        u, inside = self.event_parameter(theta)
        mats = []
        for k in range(4):
            m = np.zeros((len(u), len(self.control_points)))
            if np.any(inside):
                m[inside] = spline_basis(self.knots, self.degree, u[inside], k) / self.duration**k
            mats.append(m)
        return tuple(mats)

    def sample(self, theta: np.ndarray) -> LiftSamples:
        return LiftSamples(*(m @ self.control_points for m in self.basis(theta)))

    def area_weights(self) -> np.ndarray:
        """w with ``integral of s over the event (cam rad) = w @ c``."""
        k = self.degree
        t = self.knots
        return self.duration * (t[k + 1 :] - t[: -k - 1]) / (k + 1)

    def peak(self) -> tuple[float, float]:
        u = np.linspace(0.0, 1.0, 20001)
        s = spline_basis(self.knots, self.degree, u, 0) @ self.control_points
        i = int(np.argmax(s))
        lo, hi = u[max(i - 1, 0)], u[min(i + 1, len(u) - 1)]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            slope = spline_basis(self.knots, self.degree, np.array([mid]), 1) @ self.control_points
            lo, hi = (mid, hi) if slope[0] > 0 else (lo, mid)
        um = 0.5 * (lo + hi)
        sm = float(
            (spline_basis(self.knots, self.degree, np.array([um]), 0) @ self.control_points)[0]
        )
        return float(np.mod(self.start + um * self.duration, TWO_PI)), sm

    def with_control_points(self, control_points: np.ndarray) -> BSplineLift:
        return BSplineLift(
            np.asarray(control_points, dtype=float), self.start, self.duration, self.spline_degree
        )

    @classmethod
    def from_bezier(cls, bezier, n_control: int) -> BSplineLift:
        """The same curve as ``bezier`` (exactly, when the degrees match) on
        ``n_control`` clamped uniform coefficients, by least squares."""
        k = bezier.degree
        knots = clamped_knots(k, n_control)
        u = np.linspace(0.0, 1.0, 4 * n_control + 1)
        target = bernstein(k, u) @ bezier.control_points
        inner = slice(4, n_control - 4)  # C3 boundary zeros
        m = spline_basis(knots, k, u, 0)[:, inner]
        coef, *_ = np.linalg.lstsq(m, target, rcond=None)
        c = np.zeros(n_control)
        c[inner] = coef
        return cls(c, bezier.start, bezier.duration, k)
