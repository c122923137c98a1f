"""Torque-minimising cam design (DESIGN.md 3.5, thesis ch. 3.3).

The free control points of all lobes of a camshaft are the variables (their torques
add). Everything linear in the control points is linear in the variables:

- precision points (max lift and zero slope at its angle, user lifts at given angles,
  the check-lift timing when held fixed) are equalities, eliminated exactly by a
  null-space parametrisation ``c = c_p + Z y``, so every iterate satisfies them;
- lift >= 0, lift <= max lift, lift area, a check-lift timing window are linear
  inequalities with constant Jacobians.

The nonlinear rules (float speed, Hertz stress, curvature radii, pressure angle, face
excursion) are pointwise functions of (s, s', s'') and get exact Jacobians from
``sensitivity.py``. The objective uses ``T = P + omega^2 Q`` (spring + inertia, plus
follower friction in the same form, plus the fixed torque on the lash ramps), so the
RMS at one speed and the RMS averaged over a speed interval both come in closed form
from the moments of P and Q.

SLSQP runs from several deterministic starts; a differential-evolution search on a
penalty function is the global fallback when no start ends feasible. If even the
least-infeasible design breaks a rule, the request is impossible and a ConfigError
names the rule and by how much it fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import null_space
from scipy.optimize import differential_evolution, minimize

from camchain.config.base import ConfigError
from camchain.valvetrain.analysis import analyse_camshaft, cam_grid, cam_speed
from camchain.valvetrain.camshaft import Camshaft, Lobe
from camchain.valvetrain.lift import (
    BOUNDARY_ZEROS,
    CHECK_LIFT,
    TWO_PI,
    BezierLift,
    check_lift_angles,
    elevate,
)
from camchain.valvetrain.rocker import RollerRocker
from camchain.valvetrain.sensitivity import (
    TermsWithPartials,
    map_terms,
    point_terms,
    terms_with_partials,
)

OBJECTIVES = ("rms", "rms-range", "peak", "mix")
# Variables are control-point moves in mm: well scaled for SLSQP.
VARIABLE_SCALE = 1.0e-3
# How much the strict-maximum guard lowers the allowed lift at half an event from the
# peak (relative): keeps the maximum unique (so the written file places the event
# where the optimiser did) without restricting any real design.
PEAK_GUARD = 1.0e-3
FEASIBLE = 1.0e-6  # scaled constraint violation regarded as met by the optimiser


@dataclass(frozen=True)
class PrecisionPoint:
    """User precision point: ``lift`` (m) of lobe ``lobe`` at ``crank_angle`` (rad,
    engine convention: 0 = firing TDC of cylinder 1)."""

    lobe: str
    crank_angle: float
    lift: float


@dataclass(frozen=True)
class DesignSettings:
    """What to optimise and under which rules. Speeds are engine rpm."""

    design_rpm: float
    limit_rpm: float  # SL: float speed >= SL, Hertz <= allowable from idle to SL
    idle_rpm: float
    speed_range_rpm: tuple[float, float]
    objective: str = "rms"
    degree: int = 16
    check_timing_tol: float | None = None  # crank rad: None free, 0 fixed, > 0 window
    check_lift: float = CHECK_LIFT
    area_tolerance: float = 0.0  # relative lift-area loss allowed per lobe
    precision_points: tuple[PrecisionPoint, ...] = ()
    mix_weight: float = 0.5  # weight of the RMS ratio in "mix" (the rest on peak)
    # Cam grid of the optimiser. The independent check runs the analysis on its own
    # grid (by default also 720 points); the margin covers what lies between points.
    n_points: int = 720
    n_starts: int = 4
    seed: int = 0
    margin: float = 2.0e-3  # relative margin on speed, stress and radius limits

    def __post_init__(self):
        if self.objective not in OBJECTIVES:
            raise ConfigError(
                f"--objective {self.objective!r}: allowed are {', '.join(OBJECTIVES)}"
            )


@dataclass(frozen=True)
class StartResult:
    objective: float  # as minimised: (RMS / RMS at the start)^2, peak / peak at the start, mix
    max_violation: float  # scaled, >= 0
    iterations: int
    message: str
    origin: str  # "start design", "random start k", "global search"


@dataclass(frozen=True)
class CamshaftDesign:
    """Optimiser output for one camshaft (its own numbers; the check is separate)."""

    baseline: Camshaft
    start: Camshaft  # the baseline on the design lift law (degree-elevated)
    optimized: Camshaft
    objective_start: float  # in the objective's unit (N m)
    objective_optimized: float
    starts: tuple[StartResult, ...]
    used_global: bool
    max_violation: float


# ---------------------------------------------------------------- lift parametrisation


def design_lift(lobe: Lobe, settings: DesignSettings) -> BezierLift:
    """The lift of ``lobe`` degree-elevated to ``settings.degree``: exactly the same
    curve, with more control points to move."""
    lift = lobe.lift
    if settings.degree < lift.degree:
        raise ConfigError(
            f"--degree {settings.degree}: lobe '{lobe.name}' has a degree-{lift.degree} "
            f"lift; the design degree must be >= {lift.degree} (degree elevation keeps "
            "the curve, a lower degree would change it)"
        )
    return lift.with_control_points(elevate(lift.control_points, settings.degree))


def area_weights(lift: BezierLift) -> np.ndarray:
    """w with ``integral of s d(theta) over the event = w @ c`` (exact for a Bezier)."""
    n = lift.degree
    return np.full(n + 1, lift.duration / (n + 1))


def lift_area(lift) -> float:
    return float(area_weights(lift) @ lift.control_points)


# ---------------------------------------------------------------- problem set-up


@dataclass
class _LobeBlock:
    lobe: Lobe
    lift: BezierLift  # the start, on the design degree
    inner: slice  # free coefficients
    null: np.ndarray  # Z (n_inner, n_y)
    particular: np.ndarray  # c_p, full coefficient vector
    y_slice: slice
    idx: np.ndarray  # grid indices inside the event
    mats: tuple[np.ndarray, ...]  # (N_e, n_y): d s^(k) / d y on the event points
    offsets: tuple[np.ndarray, ...]  # s^(k) of c_p on the event points
    ramp: tuple[np.ndarray, ...]  # lash-ramp travel r, r', r'' on the event points
    lin_rows: list  # (name, A (m, n_y), b (m,)) with A y + b >= 0
    max_lift: float
    force_ref: float


def _rows(lift, theta: np.ndarray, order: int) -> np.ndarray:
    return lift.basis(np.mod(np.atleast_1d(theta), TWO_PI))[order]


def _equalities(
    block_lift, lobe: Lobe, settings: DesignSettings, ratio: float, max_lift, base_open_close
):
    """Rows E and values e of the precision points (full coefficient space)."""
    rows, vals = [], []
    peak = lobe.max_lift_angle
    rows += [_rows(block_lift, peak, 0)[0], _rows(block_lift, peak, 1)[0] * block_lift.duration]
    vals += [max_lift, 0.0]
    for p in settings.precision_points:
        if p.lobe == lobe.name:
            theta = p.crank_angle / ratio
            u, inside = block_lift.event_parameter(np.array([np.mod(theta, TWO_PI)]))
            if not inside[0] or u[0] in (0.0, 1.0):
                raise ConfigError(
                    f"precision point of lobe '{lobe.name}' at crank angle "
                    f"{np.rad2deg(p.crank_angle):.2f} deg is outside its valve event"
                )
            rows.append(_rows(block_lift, theta, 0)[0])
            vals.append(p.lift)
    if settings.check_timing_tol == 0.0:
        for theta in base_open_close:
            rows.append(_rows(block_lift, theta, 0)[0])
            vals.append(settings.check_lift)
    return np.array(rows), np.array(vals)


def _lobe_block(
    lobe: Lobe, settings: DesignSettings, theta: np.ndarray, ratio: float, y_start: int
) -> _LobeBlock:
    """Variables, equalities and linear rules of one lobe; its baseline lift is both the
    start (y = 0) and the reference of max lift, area and timing."""
    lift = design_lift(lobe, settings)
    n = len(lift.control_points)
    inner = slice(BOUNDARY_ZEROS, n - BOUNDARY_ZEROS)
    _, max_lift = lobe.lift.peak()
    base_oc = check_lift_angles(lobe.lift, settings.check_lift)
    if settings.check_timing_tol is not None and not np.all(np.isfinite(base_oc)):
        raise ConfigError(
            f"lobe '{lobe.name}': the baseline never reaches the check lift "
            f"{settings.check_lift * 1e3:g} mm, so its timing cannot be held"
        )
    e_rows, e_vals = _equalities(lift, lobe, settings, ratio, max_lift, base_oc)
    e_inner = e_rows[:, inner]
    norm = np.linalg.norm(e_inner, axis=1, keepdims=True)
    e_inner, e_vals_n = e_inner / norm, e_vals / norm[:, 0]
    c0 = lift.control_points.copy()
    residual = e_inner @ c0[inner] - e_vals_n
    correction, *_ = np.linalg.lstsq(e_inner, residual, rcond=None)
    if np.linalg.norm(e_inner @ (c0[inner] - correction) - e_vals_n) > 1e-9 * (
        1.0 + np.linalg.norm(e_vals_n)
    ):
        raise ConfigError(
            f"lobe '{lobe.name}': the precision points contradict each other "
            "(no lift of this degree passes through all of them)"
        )
    particular = c0.copy()
    particular[inner] -= correction
    null = null_space(e_inner)
    if null.shape[1] == 0:
        raise ConfigError(
            f"lobe '{lobe.name}': the precision points fix every control point of the "
            f"degree-{settings.degree} lift; raise --degree"
        )
    u, inside = lift.event_parameter(theta)
    idx = np.nonzero(inside)[0]
    full = lift.basis(theta[idx])
    mats = tuple(m[:, inner] @ null * VARIABLE_SCALE for m in full[:3])
    offsets = tuple(m @ particular for m in full[:3])
    block = _LobeBlock(
        lobe=lobe,
        lift=lift,
        inner=inner,
        null=null,
        particular=particular,
        y_slice=slice(y_start, y_start + null.shape[1]),
        idx=idx,
        mats=mats,
        offsets=offsets,
        ramp=tuple(lift.ramp(theta[idx])),
        lin_rows=[],
        max_lift=max_lift,
        # spring force at max lift: the scale of the force rules
        force_ref=lobe.rate * (lobe.preload_length + max_lift),
    )
    block.lin_rows = _linear_rows(block, settings, ratio, base_oc, u[idx])
    return block


def _lift_map(block: _LobeBlock, theta: np.ndarray, order: int = 0):
    """(A, b): s^(order)(theta) = A y + b for angles ``theta``."""
    m = _rows(block.lift, theta, order)
    return m[:, block.inner] @ block.null * VARIABLE_SCALE, m @ block.particular


def _linear_rows(block, settings, ratio, base_oc, u_event):
    lift, lmax = block.lift, block.max_lift
    m0, s0 = block.mats[0], block.offsets[0]
    rows = [("lift_nonnegative", m0 / lmax, s0 / lmax)]
    du = (u_event - (block.lobe.max_lift_angle - lift.start) % TWO_PI / lift.duration) / 0.5
    ceiling = lmax * (1.0 - PEAK_GUARD * du**2)
    rows.append(("max_lift", -m0 / lmax, (ceiling - s0) / lmax))
    w = area_weights(lift)
    area0 = lift_area(block.lobe.lift)
    a_row = (w[block.inner] @ block.null * VARIABLE_SCALE)[None, :]
    # A hair above the limit: the check integrates the written lift by dense samples.
    limit = area0 * (1.0 - settings.area_tolerance) * (1.0 + 1e-7)
    rows.append(("lift_area", a_row / area0, np.array([(w @ block.particular - limit) / area0])))
    tol = settings.check_timing_tol
    if tol is not None and tol > 0:
        h = settings.check_lift
        opening, closing = base_oc
        tol_cam = tol * (1.0 - settings.margin) / ratio
        event_theta = lift.start + u_event * lift.duration
        early = event_theta < opening - tol_cam
        late = event_theta > closing + tol_cam
        below = np.concatenate([[opening - tol_cam, closing + tol_cam], event_theta[early | late]])
        a_b, b_b = _lift_map(block, below)
        rows.append(("check_lift_timing", -a_b / h, (h - b_b) / h))
        a_a, b_a = _lift_map(block, np.array([opening + tol_cam, closing - tol_cam]))
        rows.append(("check_lift_timing", a_a / h, (b_a - h) / h))
    return rows


class _Problem:
    """Objective and constraints of one camshaft in the variables y (and the peak bound t)."""

    def __init__(self, cam: Camshaft, settings: DesignSettings, values_only: bool = False):
        self.cam, self.settings = cam, settings
        ratio = cam.crank_to_cam_ratio
        self.theta = cam_grid(settings.n_points)
        self.blocks = []
        start_y = 0
        for lobe in cam.lobes:
            block = _lobe_block(lobe, settings, self.theta, ratio, start_y)
            self.blocks.append(block)
            start_y = block.y_slice.stop
        self.ny = start_y
        self.p_fixed, self.q_fixed = _torque_off_events(self.blocks, self.theta)
        self.uses_peak = settings.objective in ("peak", "mix")
        self.nx = self.ny + (1 if self.uses_peak else 0)
        grow = 1.0 + settings.margin
        self.w_limit2 = float(cam_speed(settings.limit_rpm * grow, ratio)) ** 2
        self.w_idle2 = float(cam_speed(settings.idle_rpm, ratio)) ** 2
        self.w_design = float(cam_speed(settings.design_rpm, ratio))
        if settings.objective == "rms-range":
            n1, n2 = (float(cam_speed(v, ratio)) for v in settings.speed_range_rpm)
            # Uniform average over speed of omega^2 and omega^4 (closed form).
            self.m2 = (n2**3 - n1**3) / (3.0 * (n2 - n1))
            self.m4 = (n2**5 - n1**5) / (5.0 * (n2 - n1))
        else:
            self.m2, self.m4 = self.w_design**2, self.w_design**4
        self._cache_key = self._stack_key = None
        self.values_only = False  # the start quantities below need the Jacobians
        y0 = np.zeros(self.ny)
        self.j0 = self._moments(y0)[0]
        torque0 = self._torque(y0)[0]
        self.peak0 = float(np.max(np.abs(torque0)))
        self.scaling, self.z_bound = self._preconditioner(y0)
        self.values_only = values_only

    def _preconditioner(self, y):
        """(S, box on z): y = S z makes the Gauss-Newton Hessian of J/J0 about the
        identity in z, so SLSQP needs ~15 instead of ~170 iterations. Directions the
        objective hardly sees are floored so they stay usable by the constraints."""
        _, _, dp, dq = self._pq(y)
        dp, dq = dp - dp.mean(axis=0), dq - dq.mean(axis=0)
        h = dp.T @ dp + self.m2 * (dp.T @ dq + dq.T @ dp) + self.m4 * dq.T @ dq
        lam, vec = np.linalg.eigh(2.0 * h / (len(self.theta) * self.j0))
        lam = np.maximum(lam, 1e-4 * lam.max())
        # Box in the eigenbasis, far outside any sensible design: it only keeps SLSQP's
        # steps finite where its quadratic model is poor. (A high-degree Bezier needs
        # alternating control points of ~50 max lifts.)
        reach = 200.0 * max(b.max_lift for b in self.blocks) / VARIABLE_SCALE
        return vec / np.sqrt(lam), reach * np.sqrt(lam)

    # -- evaluation of all lobes at y, cached per y
    def _eval(self, y):
        key = y.tobytes()
        if key == self._cache_key:
            return self._cache
        out = []
        for b in self.blocks:
            yb = y[b.y_slice]
            s, s1, s2 = (m @ yb + o for m, o in zip(b.mats, b.offsets, strict=True))
            if self.values_only:  # the global search needs no derivatives
                v = point_terms(b.lobe, s, s1, s2, b.ramp)
                zero = map_terms(v, np.zeros_like)
                out.append(TermsWithPartials(v, zero, zero, zero))
            else:
                out.append(terms_with_partials(b.lobe, s, s1, s2, b.ramp))
        self._cache_key, self._cache = key, out
        return out

    @staticmethod
    def _jac(tp, name, block):
        d = [getattr(p, name) for p in (tp.d_s, tp.d_s1, tp.d_s2)]
        return sum(dk[:, None] * m for dk, m in zip(d, block.mats, strict=True))

    def _pq(self, y):
        """P and Q of T = P + omega^2 Q + bearing on the full grid, with Jacobians."""
        n = len(self.theta)
        p, q = self.p_fixed.copy(), self.q_fixed.copy()
        dp, dq = np.zeros((n, self.ny)), np.zeros((n, self.ny))
        for b, tp in zip(self.blocks, self._eval(y), strict=True):
            k = b.lobe.copies
            mu = b.lobe.follower.friction_coefficient
            v = tp.value
            p[b.idx] += k * (v.spring_torque + mu * v.force_static * v.friction_arm)
            q[b.idx] += k * (v.inertial_torque + mu * v.force_inertial * v.friction_arm)
            jp = self._jac(tp, "spring_torque", b)
            jq = self._jac(tp, "inertial_torque", b)
            if mu > 0:
                ja = self._jac(tp, "friction_arm", b)
                jp = jp + mu * (
                    self._jac(tp, "force_static", b) * v.friction_arm[:, None]
                    + v.force_static[:, None] * ja
                )
                jq = jq + mu * (
                    self._jac(tp, "force_inertial", b) * v.friction_arm[:, None]
                    + v.force_inertial[:, None] * ja
                )
            dp[b.idx, b.y_slice] += k * jp
            dq[b.idx, b.y_slice] += k * jq
        return p, q, dp, dq

    def _moments(self, y):
        """J = var P + 2 m2 cov(P, Q) + m4 var Q (mean squared fluctuation) and dJ/dy."""
        p, q, dp, dq = self._pq(y)
        pt, qt = p - p.mean(), q - q.mean()
        n = len(p)
        j = float(np.mean(pt**2) + 2 * self.m2 * np.mean(pt * qt) + self.m4 * np.mean(qt**2))
        grad = (2.0 / n) * ((pt + self.m2 * qt) @ dp + (self.m2 * pt + self.m4 * qt) @ dq)
        return j, grad

    def _torque(self, y):
        p, q, dp, dq = self._pq(y)
        w2 = self.w_design**2
        bearing = self.cam.bearing_friction + self.cam.bearing_viscous * self.w_design
        return p + w2 * q + bearing, dp + w2 * dq

    # -- objective in x = (y, [t])
    def objective(self, x):
        y = x[: self.ny]
        grad = np.zeros(self.nx)
        obj = self.settings.objective
        if obj in ("rms", "rms-range"):
            j, g = self._moments(y)
            grad[: self.ny] = g / self.j0
            return j / self.j0, grad
        if obj == "peak":
            grad[-1] = 1.0
            return float(x[-1]), grad
        w = self.settings.mix_weight
        j, g = self._moments(y)
        ratio = math.sqrt(max(j, 0.0) / self.j0)
        grad[: self.ny] = w * g / (2.0 * self.j0 * max(ratio, 1e-12))
        grad[-1] = 1.0 - w
        return w * ratio + (1.0 - w) * float(x[-1]), grad

    def objective_value(self, y) -> float:
        """The objective at y: RMS, range RMS or peak in N m; the mix is dimensionless."""
        obj = self.settings.objective
        rms = math.sqrt(max(self._moments(y)[0], 0.0))
        peak = float(np.max(np.abs(self._torque(y)[0])))
        if obj in ("rms", "rms-range"):
            return rms
        if obj == "peak":
            return peak
        w = self.settings.mix_weight
        return w * rms / math.sqrt(self.j0) + (1.0 - w) * peak / self.peak0

    # -- constraints g(x) >= 0, grouped by rule
    def constraint_groups(self, x):
        y = x[: self.ny]
        groups = []
        cam = self.cam
        s = self.settings
        for b, tp in zip(self.blocks, self._eval(y), strict=True):
            v = tp.value
            name = b.lobe.name
            zero = np.zeros((len(b.idx), self.nx))

            def put(jac_y, b=b, zero=zero):
                out = zero.copy()
                out[:, b.y_slice] = jac_y
                return out

            fa, fb = self._jac(tp, "force_static", b), self._jac(tp, "force_inertial", b)
            f_ref = b.force_ref
            groups.append(
                (
                    "float_speed",
                    name,
                    (v.force_static + self.w_limit2 * v.force_inertial) / f_ref,
                    put((fa + self.w_limit2 * fb) / f_ref),
                )
            )
            # p_max <= p_allow  <=>  Fc <= c_h R, from p^2 = Fc E* / (pi w R)
            p_allow = cam.allowable_hertz * (1.0 - s.margin)
            c_h = p_allow**2 * np.pi * _contact_width(b.lobe) / b.lobe.contact_modulus
            jr = self._jac(tp, "hertz_radius", b)
            for w2 in (self.w_idle2, self.w_limit2):
                fc = v.force_static + w2 * v.force_inertial
                groups.append(
                    (
                        "hertz_stress",
                        name,
                        (c_h * v.hertz_radius - fc) / f_ref,
                        put((c_h * jr - fa - w2 * fb) / f_ref),
                    )
                )
            r_min = cam.min_convex_radius * (1.0 + s.margin)
            if v.pitch_curvature is not None:
                r = b.lobe.follower.roller_radius
                jk = self._jac(tp, "pitch_curvature", b)
                scale = r_min + r
                groups.append(
                    ("min_convex_radius", name, 1.0 - scale * v.pitch_curvature, put(-scale * jk))
                )
                r_conc = cam.min_concave_radius * (1.0 + s.margin)
                if r_conc > r:
                    scale = r_conc - r
                    groups.append(
                        (
                            "min_concave_radius",
                            name,
                            1.0 + scale * v.pitch_curvature,
                            put(scale * jk),
                        )
                    )
            if v.profile_radius is not None:
                jr = self._jac(tp, "profile_radius", b)
                groups.append(
                    ("min_convex_radius", name, v.profile_radius / r_min - 1.0, put(jr / r_min))
                )
            if v.pressure_cos2 is not None:
                c2 = math.cos(cam.max_pressure_angle * (1.0 - s.margin)) ** 2
                groups.append(
                    (
                        "pressure_angle",
                        name,
                        v.pressure_cos2 - c2,
                        put(self._jac(tp, "pressure_cos2", b)),
                    )
                )
            if v.face_excursion is not None:
                lim = b.lobe.follower.face_limit * (1.0 - s.margin)
                je = self._jac(tp, "face_excursion", b)
                groups.append(
                    ("face_excursion", name, 1.0 - v.face_excursion / lim, put(-je / lim))
                )
                groups.append(("face_excursion", name, 1.0 + v.face_excursion / lim, put(je / lim)))
            for rule, a_mat, b_vec in b.lin_rows:
                jac = np.zeros((len(b_vec), self.nx))
                jac[:, b.y_slice] = a_mat
                groups.append((rule, name, a_mat @ y[b.y_slice] + b_vec, jac))
        if self.uses_peak:
            t, dt = self._torque(y)
            # t >= T / peak0 and t >= -T / peak0 at every angle
            below = np.hstack([-dt / self.peak0, np.ones((len(t), 1))])
            above = np.hstack([dt / self.peak0, np.ones((len(t), 1))])
            groups.append(("peak_bound", cam.name, x[-1] - t / self.peak0, below))
            groups.append(("peak_bound", cam.name, x[-1] + t / self.peak0, above))
        return groups

    def _stacked(self, x):
        """(g, dg/dx) at x, cached: SLSQP asks for both at the same point."""
        key = x.tobytes()
        if key != self._stack_key:
            groups = self.constraint_groups(x)
            self._stack = (
                np.concatenate([g[2] for g in groups]),
                np.vstack([g[3] for g in groups]),
            )
            self._stack_key = key
        return self._stack

    def constraints(self, x):
        return self._stacked(x)[0]

    def constraints_jac(self, x):
        return self._stacked(x)[1]

    def start_x(self, y):
        if not self.uses_peak:
            return y.copy()
        t = float(np.max(np.abs(self._torque(y)[0]))) / self.peak0
        return np.append(y, t)

    def y_of(self, other: Camshaft) -> np.ndarray:
        """Variables of a design that meets the same precision points (projected)."""
        y = np.zeros(self.ny)
        for b, lobe in zip(self.blocks, other.lobes, strict=True):
            c = design_lift(lobe, self.settings).control_points
            y[b.y_slice] = b.null.T @ (c - b.particular)[b.inner] / VARIABLE_SCALE
        return y

    def lobes_at(self, y) -> tuple[Lobe, ...]:
        out = []
        for b in self.blocks:
            c = b.particular.copy()
            c[b.inner] += b.null @ y[b.y_slice] * VARIABLE_SCALE
            out.append(replace(b.lobe, lift=b.lift.with_control_points(c)))
        return tuple(out)


def _torque_off_events(blocks, theta) -> tuple[np.ndarray, np.ndarray]:
    """P and Q where no valve event is (so no design variable acts): on the lash ramps
    the follower moves while the valve stays seated. Taken from the analysis; zero
    without ramps. Off the event the contact force is ``omega^2 b`` (no spring), so the
    analysis' clipped friction ``mu max(Fc, 0)`` is ``omega^2 mu max(b, 0)``."""
    p, q = np.zeros(len(theta)), np.zeros(len(theta))
    for b in blocks:
        r = b.lobe.respond(theta)
        off = np.ones(len(theta), dtype=bool)
        off[b.idx] = False
        k, mu = b.lobe.copies, b.lobe.follower.friction_coefficient
        p[off] += k * r.spring_torque[off]
        q[off] += k * (
            0.5 * r.inertia_slope[off]
            + mu * np.maximum(r.force_inertial[off], 0.0) * r.friction_arm[off]
        )
    return p, q


def _contact_width(lobe: Lobe) -> float:
    f = lobe.follower
    return f.roller_width if isinstance(f, RollerRocker) else f.lobe_width


def _max_violation(problem: _Problem, x) -> float:
    """Largest scaled violation at x; infinite where a term is NaN (a follower out of
    reach), which max(0, -nan) would have called feasible."""
    g = problem.constraints(x)
    if not np.all(np.isfinite(g)):
        return math.inf
    return float(max(0.0, -np.min(g)))


def _worst_by_rule(problem: _Problem, x) -> dict[tuple[str, str], float]:
    """(lobe, rule) -> smallest scaled g at x (< 0: broken)."""
    worst: dict[tuple[str, str], float] = {}
    for rule, lobe, values, _ in problem.constraint_groups(x):
        key = (lobe, rule)
        worst[key] = min(worst.get(key, np.inf), float(np.min(values)))
    return worst


class _Scaled:
    """The problem in the preconditioned variables x' = (z, [t]), x = (S z, [t])."""

    def __init__(self, problem: _Problem):
        self.p = problem
        self.full = np.eye(problem.nx)
        self.full[: problem.ny, : problem.ny] = problem.scaling
        self.inverse = np.linalg.inv(self.full)

    def to_x(self, xs):
        return self.full @ xs

    def objective(self, xs):
        f, g = self.p.objective(self.to_x(xs))
        return f, self.full.T @ g

    def constraints(self, xs):
        return self.p.constraints(self.to_x(xs))

    def constraints_jac(self, xs):
        return self.p.constraints_jac(self.to_x(xs)) @ self.full


def _slsqp(problem: _Problem, x0, maxiter=300):
    """SLSQP from x0 in the preconditioned variables -> (x, iterations, message)."""
    sc = _Scaled(problem)
    cons = [{"type": "ineq", "fun": sc.constraints, "jac": sc.constraints_jac}]
    bounds = [(-b, b) for b in problem.z_bound] + [(None, None)] * (problem.nx - problem.ny)
    z0 = sc.inverse @ x0
    z0[: problem.ny] = np.clip(z0[: problem.ny], -problem.z_bound, problem.z_bound)
    # An iterate outside the rocker's reach gives NaN terms; SLSQP then stops and the
    # caller treats that start as failed (no warning needed).
    with np.errstate(invalid="ignore"):
        res = minimize(
            sc.objective,
            z0,
            jac=True,
            method="SLSQP",
            constraints=cons,
            bounds=bounds,
            options={"maxiter": maxiter, "ftol": 1e-10},
        )
    return sc.to_x(res.x), int(res.nit), str(res.message)


def _global_search(problem: _Problem, seed: int):
    """Differential evolution on a penalty function (on a coarser grid, same variables:
    the null space does not depend on the grid), then polished by SLSQP."""
    bound = 3.0 * max(b.max_lift for b in problem.blocks) / VARIABLE_SCALE
    coarse = _Problem(problem.cam, replace(problem.settings, n_points=240), values_only=True)

    def penalised(y):
        x = coarse.start_x(y)
        with np.errstate(invalid="ignore"):
            g = coarse.constraints(x)
            value = coarse.objective(x)[0] + 1e3 * float(np.sum(np.minimum(g, 0.0) ** 2))
        return value if np.isfinite(value) else 1e30

    de = differential_evolution(
        penalised,
        [(-bound, bound)] * problem.ny,
        seed=seed,
        maxiter=20,
        popsize=5,
        tol=1e-8,
        polish=False,
        init="sobol",
    )
    return _slsqp(problem, problem.start_x(de.x))


def _phase_one(problem: _Problem, x0):
    """Least-infeasible design: minimise r subject to g(x) + r >= 0, in the
    preconditioned variables (as the design solve)."""
    sc = _Scaled(problem)

    def obj(w):
        grad = np.zeros_like(w)
        grad[-1] = 1.0
        return float(w[-1]), grad

    def con(w):
        return sc.constraints(w[:-1]) + w[-1]

    def con_jac(w):
        j = sc.constraints_jac(w[:-1])
        return np.hstack([j, np.ones((j.shape[0], 1))])

    w0 = np.append(sc.inverse @ x0, _max_violation(problem, x0) + 1e-3)
    with np.errstate(invalid="ignore"):
        res = minimize(
            obj,
            w0,
            jac=True,
            method="SLSQP",
            constraints=[{"type": "ineq", "fun": con, "jac": con_jac}],
            options={"maxiter": 300, "ftol": 1e-12},
        )
    return sc.to_x(res.x[:-1])


def optimize_camshaft(
    cam: Camshaft,
    settings: DesignSettings,
    extra_starts: tuple[Camshaft, ...] = (),
    from_baseline: bool = True,
) -> CamshaftDesign:
    """The camshaft whose lobes minimise the objective under every rule. ``cam`` is the
    baseline (the rules refer to it, and it is the first start unless
    ``from_baseline`` is False); ``extra_starts`` are further start designs (e.g. the
    design optimum for the bound study)."""
    problem = _Problem(cam, settings)
    rng = np.random.default_rng(settings.seed)
    y0 = np.zeros(problem.ny)
    origins = [("start design", y0)] if from_baseline else []
    for k, other in enumerate(extra_starts):
        origins.append((f"given start {k + 1}", problem.y_of(other)))
    for k in range(max(settings.n_starts - 1, 0)):
        origins.append((f"random start {k + 1}", rng.normal(0.0, 0.3, problem.ny)))
    results, best, tried = [], None, []

    def keep_if_better(x):
        nonlocal best
        if _max_violation(problem, x) <= FEASIBLE:
            obj = problem.objective(x)[0]
            if best is None or obj < best[0]:
                best = (obj, x)

    def attempt(x0, origin, solve=_slsqp):
        # A feasible start point is a candidate too: never worse than where it began
        # (SLSQP can end above its start, or infeasible from a feasible one).
        if x0 is not None:
            keep_if_better(x0)
        x, nit, message = solve(problem, x0)
        finite = bool(np.all(np.isfinite(x)))
        viol = _max_violation(problem, x) if finite else np.inf
        obj = problem.objective(x)[0] if finite else np.inf
        results.append(StartResult(obj, viol, nit, message, origin))
        if finite:
            keep_if_better(x)
            tried.append(x)
        return x if finite else problem.start_x(y0)

    for origin, y in origins:
        attempt(problem.start_x(y), origin)
    used_global = False
    if best is None:
        # No start ended feasible: the least-infeasible design from the least-violating
        # end point; if that is still infeasible, the global search is the last resort.
        ends = [problem.start_x(y0), *tried]
        x_least = _phase_one(problem, min(ends, key=lambda x: _max_violation(problem, x)))
        if _max_violation(problem, x_least) <= FEASIBLE:
            attempt(x_least, "least-infeasible point")
        else:
            used_global = True
            x_global = attempt(None, "global search", lambda p, _: _global_search(p, settings.seed))
            x_least = _phase_one(problem, x_global)
            if _max_violation(problem, x_least) <= FEASIBLE:
                attempt(x_least, "least-infeasible point after the global search")
    if best is None:
        raise ConfigError(_infeasible_message(problem, x_least))
    keep_if_better(problem.start_x(y0))  # the baseline, also when it was not a start
    x = best[1]
    y = x[: problem.ny]
    return CamshaftDesign(
        baseline=cam,
        start=cam.with_lobes(problem.lobes_at(y0)),
        optimized=cam.with_lobes(problem.lobes_at(y)),
        objective_start=problem.objective_value(y0),
        objective_optimized=problem.objective_value(y),
        starts=tuple(results),
        used_global=used_global,
        max_violation=_max_violation(problem, x),
    )


_SHOW = {"Pa": (1e-6, "MPa"), "m": (1e3, "mm"), "rad": (180.0 / np.pi, "deg"), "rpm": (1.0, "rpm")}


def _infeasible_message(problem: _Problem, x) -> str:
    """Which rules the least-infeasible design breaks and by how much (checked by the
    analysis, in engineering units), and the highest SL any lift of this degree meets."""
    s = problem.settings
    cam = problem.cam.with_lobes(problem.lobes_at(x[: problem.ny]))
    analysis = analyse_camshaft(
        cam, [s.design_rpm], s.n_points, idle_rpm=s.idle_rpm, limit_rpm=s.limit_rpm
    )
    parts = []
    for c in analysis.summary.checks:
        if not c.holds:
            scale, unit = _SHOW.get(c.unit, (1.0, c.unit))
            rel = "<" if c.kind == "min" else ">"
            short = abs(c.value - c.limit) * scale
            parts.append(
                f"{c.name} of lobe '{c.lobe}' {c.value * scale:.1f} {unit} {rel} "
                f"{c.limit * scale:.1f} {unit} (off by {short:.1f} {unit})"
            )
    # Rules the analysis does not check, by the optimiser's numbers (the peak bound is
    # an auxiliary of the peak objective, not a rule).
    skip = {c.name for c in analysis.summary.checks} | {"peak_bound"}
    worst = _worst_by_rule(problem, x)
    for (lobe, rule), value in sorted(worst.items(), key=lambda kv: kv[1]):
        if value < -FEASIBLE and rule not in skip:
            parts.append(f"{rule} of lobe '{lobe}' (off by {100 * -value:.3g} % of its limit)")
    if not parts:
        parts.append("no rule by more than the optimiser's tolerance")
    message = (
        f"impossible request: no degree-{s.degree} lift meets every rule with SL "
        f"{s.limit_rpm:.0f} rpm; the least-infeasible lift found fails " + "; ".join(parts)
    )
    best_sl = _highest_feasible_limit(problem)
    if best_sl is None:
        message += ". The rules cannot be met at any SL above idle."
    else:
        message += (
            f". The highest SL any lift of this degree meets with every other rule held is "
            f"about {best_sl:.0f} rpm ({s.limit_rpm - best_sl:.0f} rpm short of the request)."
        )
    return message


def _highest_feasible_limit(problem: _Problem) -> float | None:
    """Highest SL (engine rpm) for which a lift meeting every rule is found: bisection
    between idle and the requested SL with a least-infeasibility solve at each step."""
    s = problem.settings

    def feasible(limit_rpm: float) -> bool:
        # a coarser grid: this only estimates how far off the request is
        trial = _Problem(problem.cam, replace(s, limit_rpm=limit_rpm, n_points=360))
        x = _phase_one(trial, trial.start_x(np.zeros(trial.ny)))
        return _max_violation(trial, x) <= FEASIBLE

    lo, hi = s.idle_rpm, s.limit_rpm
    if not feasible(lo):
        return None
    while hi - lo > 1e-2 * s.limit_rpm:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if feasible(mid) else (lo, mid)
    return lo


BOUND_DEGREE = 40


def bound_camshaft(
    cam: Camshaft, design: CamshaftDesign, settings: DesignSettings, degree: int = BOUND_DEGREE
) -> CamshaftDesign:
    """The same problem with a far more flexible lift (a Bezier of ``degree``), started
    from the design optimum: degree elevation keeps that design exactly, so the bound is
    never worse than the design and estimates the best any profile can do."""
    if degree <= settings.degree:
        raise ConfigError(f"bound degree {degree} must exceed the design degree {settings.degree}")
    wide = replace(settings, degree=degree, n_starts=0)
    return optimize_camshaft(cam, wide, extra_starts=(design.optimized,), from_baseline=False)
