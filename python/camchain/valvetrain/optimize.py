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
follower friction in the same form), so the RMS at one speed and the RMS averaged over
a speed interval both come in closed form from the moments of P and Q.

SLSQP runs from several deterministic starts; a differential-evolution search on a
penalty function is the global fallback when no start ends feasible. If even the
least-infeasible design breaks a rule, the request is impossible and a ConfigError
names the rule and by how much it fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.linalg import null_space
from scipy.optimize import differential_evolution, minimize

from camchain.config.base import ConfigError
from camchain.valvetrain.analysis import cam_grid, cam_speed
from camchain.valvetrain.bspline import BSplineLift
from camchain.valvetrain.camshaft import Camshaft, Lobe
from camchain.valvetrain.lift import BOUNDARY_ZEROS, TWO_PI, BezierLift, elevate
from camchain.valvetrain.rocker import RollerRocker
from camchain.valvetrain.sensitivity import terms_with_partials

OBJECTIVES = ("rms", "rms-range", "peak", "mix")
CHECK_LIFT = 1.0e-3  # m, the usual check height of valve timing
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
    n_points: int = 1440  # cam grid of the optimiser (the check uses its own)
    n_starts: int = 4
    seed: int = 0
    margin: float = 2.0e-3  # relative margin on speed, stress and radius limits
    bspline_control: int | None = None  # B-spline of this many coefficients (bound)


@dataclass(frozen=True)
class StartResult:
    objective: float  # objective / its value at the start design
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
    groups: dict[str, float] = field(default_factory=dict)  # worst scaled value per rule


# ---------------------------------------------------------------- lift parametrisation


def design_lift(lobe: Lobe, settings: DesignSettings):
    """The baseline lift of ``lobe`` on the design law: Bezier elevated to
    ``settings.degree`` (exactly the same curve), or the B-spline of the bound."""
    lift = lobe.lift
    if settings.degree < lift.degree:
        raise ConfigError(
            f"--degree {settings.degree}: lobe '{lobe.name}' has a degree-{lift.degree} "
            f"lift; the design degree must be >= {lift.degree} (degree elevation keeps "
            "the curve, a lower degree would change it)"
        )
    if settings.degree < 2 * BOUNDARY_ZEROS + 1:
        raise ConfigError(f"--degree {settings.degree}: needs at least {2 * BOUNDARY_ZEROS + 1}")
    bezier = BezierLift(elevate(lift.control_points, settings.degree), lift.start, lift.duration)
    if settings.bspline_control is None:
        return bezier
    return BSplineLift.from_bezier(bezier, settings.bspline_control)


def area_weights(lift) -> np.ndarray:
    """w with ``integral of s d(theta) over the event = w @ c`` (exact)."""
    if isinstance(lift, BSplineLift):
        return lift.area_weights()
    n = lift.degree
    return np.full(n + 1, lift.duration / (n + 1))


def lift_area(lift) -> float:
    return float(area_weights(lift) @ lift.control_points)


def check_lift_angles(lift, height: float, n: int = 20001) -> tuple[float, float]:
    """Cam angles (rad, unwrapped from the event start) where the lift first reaches
    ``height`` on opening and last leaves it on closing (linear between dense samples)."""
    theta = lift.start + np.linspace(0.0, lift.duration, n)
    s = lift.sample(np.mod(theta, TWO_PI)).s
    above = np.nonzero(s >= height)[0]
    if len(above) == 0:
        return math.nan, math.nan
    i, j = above[0], above[-1]

    def cross(k0, k1):
        t = (height - s[k0]) / (s[k1] - s[k0])
        return float(theta[k0] + t * (theta[k1] - theta[k0]))

    opening = cross(i - 1, i) if i > 0 else float(theta[0])
    closing = cross(j, j + 1) if j + 1 < n else float(theta[-1])
    return opening, closing


def _wrap_near(angle: float, reference: float) -> float:
    """``angle`` shifted by whole turns to lie within half a turn of ``reference``."""
    return reference + float(np.mod(angle - reference + np.pi, TWO_PI) - np.pi)


# ---------------------------------------------------------------- problem set-up


@dataclass
class _LobeBlock:
    lobe: Lobe
    lift: object  # BezierLift | BSplineLift on the design law (the start)
    inner: slice  # free coefficients
    null: np.ndarray  # Z (n_inner, n_y)
    particular: np.ndarray  # c_p, full coefficient vector
    y_slice: slice
    idx: np.ndarray  # grid indices inside the event
    mats: tuple[np.ndarray, ...]  # (N_e, n_y): d s^(k) / d y on the event points
    offsets: tuple[np.ndarray, ...]  # s^(k) of c_p on the event points
    lin_rows: list  # (name, A (m, n_y), b (m,)) with A y + b >= 0
    max_lift: float
    force_ref: float


def _rows(lift, theta: np.ndarray, order: int) -> np.ndarray:
    return lift.basis(np.mod(np.atleast_1d(theta), TWO_PI))[order]


def _equalities(block_lift, lobe: Lobe, settings: DesignSettings, ratio: float, base_open_close):
    """Rows E and values e of the precision points (full coefficient space)."""
    _, max_lift = lobe.lift.peak()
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
    lift = design_lift(lobe, settings)
    n = len(lift.control_points)
    inner = slice(BOUNDARY_ZEROS, n - BOUNDARY_ZEROS)
    base_oc = check_lift_angles(lobe.lift, settings.check_lift)
    if settings.check_timing_tol is not None and not np.all(np.isfinite(base_oc)):
        raise ConfigError(
            f"lobe '{lobe.name}': the baseline never reaches the check lift "
            f"{settings.check_lift * 1e3:g} mm, so its timing cannot be held"
        )
    e_rows, e_vals = _equalities(lift, lobe, settings, ratio, base_oc)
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
    _, max_lift = lobe.lift.peak()
    ny = null.shape[1]
    force_ref = lobe.rate * (lobe.preload_length + max_lift)
    block = _LobeBlock(
        lobe,
        lift,
        inner,
        null,
        particular,
        slice(y_start, y_start + ny),
        idx,
        mats,
        offsets,
        [],
        max_lift,
        force_ref,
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

    def __init__(self, cam: Camshaft, settings: DesignSettings):
        if settings.objective not in OBJECTIVES:
            raise ConfigError(
                f"--objective {settings.objective!r}: allowed are {', '.join(OBJECTIVES)}"
            )
        self.cam, self.settings = cam, settings
        ratio = cam.crank_to_cam_ratio
        self.theta = cam_grid(settings.n_points)
        self.blocks = []
        start = 0
        for lobe in cam.lobes:
            block = _lobe_block(lobe, settings, self.theta, ratio, start)
            self.blocks.append(block)
            start = block.y_slice.stop
        self.ny = start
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
        self._cache_key = None
        y0 = np.zeros(self.ny)
        self.j0 = self._moments(y0)[0]
        torque0 = self._torque(y0)[0]
        self.peak0 = float(np.max(np.abs(torque0)))

    # -- evaluation of all lobes at y, cached per y
    def _eval(self, y):
        key = y.tobytes()
        if key == self._cache_key:
            return self._cache
        out = []
        for b in self.blocks:
            yb = y[b.y_slice]
            s, s1, s2 = (m @ yb + o for m, o in zip(b.mats, b.offsets, strict=True))
            out.append(terms_with_partials(b.lobe, s, s1, s2))
        self._cache_key, self._cache = key, out
        return out

    @staticmethod
    def _jac(tp, name, block):
        d = [getattr(p, name) for p in (tp.d_s, tp.d_s1, tp.d_s2)]
        return sum(dk[:, None] * m for dk, m in zip(d, block.mats, strict=True))

    def _pq(self, y):
        """P and Q of T = P + omega^2 Q + bearing on the full grid, with Jacobians."""
        n = len(self.theta)
        p, q = np.zeros(n), np.zeros(n)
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
        """The objective in N m at y (RMS, range RMS, peak or the mix)."""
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
            shrink = (1.0 - s.margin) ** 2
            c_h = (
                cam.allowable_hertz**2
                * shrink
                * np.pi
                * _contact_width(b.lobe)
                / (b.lobe.contact_modulus)
            )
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

    def constraints(self, x):
        return np.concatenate([g[2] for g in self.constraint_groups(x)])

    def constraints_jac(self, x):
        return np.vstack([g[3] for g in self.constraint_groups(x)])

    def start_x(self, y):
        if not self.uses_peak:
            return y.copy()
        t = float(np.max(np.abs(self._torque(y)[0]))) / self.peak0
        return np.append(y, t)

    def lobes_at(self, y) -> tuple[Lobe, ...]:
        out = []
        for b in self.blocks:
            c = b.particular.copy()
            c[b.inner] += b.null @ y[b.y_slice] * VARIABLE_SCALE
            out.append(replace(b.lobe, lift=b.lift.with_control_points(c)))
        return tuple(out)


def _contact_width(lobe: Lobe) -> float:
    f = lobe.follower
    return f.roller_width if isinstance(f, RollerRocker) else f.lobe_width


def _max_violation(problem: _Problem, x) -> float:
    return float(max(0.0, -np.min(problem.constraints(x))))


def _worst_by_group(problem: _Problem, x) -> dict[str, float]:
    worst: dict[str, float] = {}
    for rule, lobe, values, _ in problem.constraint_groups(x):
        key = f"{lobe}.{rule}"
        worst[key] = min(worst.get(key, np.inf), float(np.min(values)))
    return worst


def _slsqp(problem: _Problem, x0, maxiter=300):
    cons = [{"type": "ineq", "fun": problem.constraints, "jac": problem.constraints_jac}]
    return minimize(
        problem.objective,
        x0,
        jac=True,
        method="SLSQP",
        constraints=cons,
        options={"maxiter": maxiter, "ftol": 1e-10},
    )


def _global_search(problem: _Problem, seed: int):
    """Differential evolution on a penalty function, then polished by SLSQP."""
    bound = 3.0 * max(b.max_lift for b in problem.blocks) / VARIABLE_SCALE

    def penalised(y):
        x = problem.start_x(y)
        g = problem.constraints(x)
        return problem.objective(x)[0] + 1e3 * float(np.sum(np.minimum(g, 0.0) ** 2))

    de = differential_evolution(
        penalised,
        [(-bound, bound)] * problem.ny,
        seed=seed,
        maxiter=60,
        popsize=8,
        tol=1e-8,
        polish=False,
        init="sobol",
    )
    return _slsqp(problem, problem.start_x(de.x))


def _phase_one(problem: _Problem, x0):
    """Least-infeasible design: minimise r subject to g(x) + r >= 0."""

    def obj(z):
        grad = np.zeros_like(z)
        grad[-1] = 1.0
        return float(z[-1]), grad

    def con(z):
        return problem.constraints(z[:-1]) + z[-1]

    def con_jac(z):
        j = problem.constraints_jac(z[:-1])
        return np.hstack([j, np.ones((j.shape[0], 1))])

    z0 = np.append(x0, _max_violation(problem, x0) + 1e-3)
    res = minimize(
        obj,
        z0,
        jac=True,
        method="SLSQP",
        constraints=[{"type": "ineq", "fun": con, "jac": con_jac}],
        options={"maxiter": 300, "ftol": 1e-12},
    )
    return res.x[:-1]


def optimize_camshaft(cam: Camshaft, settings: DesignSettings) -> CamshaftDesign:
    """The camshaft whose lobes minimise the objective under every rule."""
    problem = _Problem(cam, settings)
    rng = np.random.default_rng(settings.seed)
    y0 = np.zeros(problem.ny)
    origins = [("start design", y0)]
    for k in range(max(settings.n_starts - 1, 0)):
        origins.append((f"random start {k + 1}", rng.normal(0.0, 0.3, problem.ny)))
    results, best = [], None
    for origin, y in origins:
        res = _slsqp(problem, problem.start_x(y))
        viol = _max_violation(problem, res.x)
        obj = problem.objective(res.x)[0]
        results.append(StartResult(obj, viol, int(res.nit), str(res.message), origin))
        if viol <= FEASIBLE and (best is None or obj < best[0]):
            best = (obj, res.x)
    used_global = False
    if best is None:
        used_global = True
        res = _global_search(problem, settings.seed)
        viol = _max_violation(problem, res.x)
        obj = problem.objective(res.x)[0]
        results.append(StartResult(obj, viol, int(res.nit), str(res.message), "global search"))
        if viol <= FEASIBLE:
            best = (obj, res.x)
    if best is None:
        raise ConfigError(_infeasible_message(problem, _phase_one(problem, problem.start_x(y0))))
    x = best[1]
    # Never worse than a feasible start: keep the start if no start improved on it.
    x_start = problem.start_x(y0)
    if _max_violation(problem, x_start) <= FEASIBLE and problem.objective(x_start)[0] < best[0]:
        x = x_start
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
        groups=_worst_by_group(problem, x),
    )


def _infeasible_message(problem: _Problem, x) -> str:
    """Name the rule the least-infeasible design breaks most, in engineering units."""
    from camchain.valvetrain.checks import float_speed

    s = problem.settings
    worst = _worst_by_group(problem, x)
    key = min(worst, key=worst.get)
    lobe_name, rule = key.split(".", 1)
    lobes = {lobe.name: lobe for lobe in problem.lobes_at(x[: problem.ny])}
    theta = problem.theta
    if rule == "float_speed":
        lobe = lobes[lobe_name]
        w, _ = float_speed(lobe.respond(theta))
        reach = w * 60.0 / TWO_PI * problem.cam.crank_to_cam_ratio
        # the best float speed with every other rule held
        reach = max(reach, _best_float_speed(problem, x, lobe_name))
        return (
            f"impossible request: float speed >= SL {s.limit_rpm:.0f} rpm (lobe '{lobe_name}') "
            f"cannot be met: the best lift found that keeps the other rules reaches "
            f"{reach:.0f} rpm, {s.limit_rpm - reach:.0f} rpm short "
            f"({100 * (s.limit_rpm - reach) / s.limit_rpm:.1f} % below SL)"
        )
    return (
        f"impossible request: rule '{rule}' of lobe '{lobe_name}' cannot be met: the "
        f"least-infeasible design still misses it by {100 * -worst[key]:.2f} % of its "
        f"scale (with SL {s.limit_rpm:.0f} rpm)"
    )


def _best_float_speed(problem: _Problem, x0, lobe_name: str) -> float:
    """Highest float speed (engine rpm) of ``lobe_name`` with every other rule met:
    bisection on SL with a feasibility solve at each step."""
    s = problem.settings
    lo, hi = 0.0, s.limit_rpm
    x_try = x0
    for _ in range(12):
        mid = 0.5 * (lo + hi)
        trial = _Problem(problem.cam, replace(s, limit_rpm=mid, margin=0.0, n_starts=1))
        x_try = _phase_one(trial, trial.start_x(np.zeros(trial.ny)))
        if _max_violation(trial, x_try) <= FEASIBLE:
            lo = mid
        else:
            hi = mid
    return lo
