"""Drive layout: the belt path round sprockets and guide shoes, and the initial
wrap of the chain (pins placed along the path pitch by pitch).

The path is the closed curve a taut chain follows: arcs on the sprockets
(inside the loop) and on the guide shoes that touch it (outside the loop),
joined by common tangents. The slack guide is turned about its pivot until a
chain of the given link count closes exactly, which fixes the tensioner
plunger position: the taut wrap the static solve (`camchain.drive.equilibrium`)
starts from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from camchain.config.base import ConfigError
from camchain.config.drive import DriveConfig, GuideConfig, ShoeConfig

#: Largest guide turn [rad] the assembly tries when closing the chain.
GUIDE_SWING = 0.1

#: Path sampling step [m]: far below the pitch, so chords follow the arcs.
PATH_STEP = 20e-6


@dataclass(frozen=True)
class Circle:
    """A wrap element: a sprocket (inside the loop) or a shoe (outside)."""

    name: str
    centre: tuple[float, float]
    radius: float
    inside: bool


@dataclass(frozen=True)
class ShoeArc:
    """A shoe as an arc: centre, radius, direction of its middle, half angle."""

    centre: tuple[float, float]
    radius: float
    mid_angle: float
    half_angle: float


def rotate_about(p, pivot, angle: float) -> tuple[float, float]:
    c, s = math.cos(angle), math.sin(angle)
    dx, dy = p[0] - pivot[0], p[1] - pivot[1]
    return (pivot[0] + c * dx - s * dy, pivot[1] + s * dx + c * dy)


def interior_point(cfg: DriveConfig) -> tuple[float, float]:
    xs = [s.centre[0] for s in cfg.sprockets]
    ys = [s.centre[1] for s in cfg.sprockets]
    return (sum(xs) / len(xs), sum(ys) / len(ys))


def shoe_arc(shoe: ShoeConfig, inside: tuple[float, float]) -> ShoeArc:
    """The shoe circle through start and end, bulging towards the loop inside."""
    (x0, y0), (x1, y1) = shoe.start, shoe.end
    mx, my = (x0 + x1) / 2, (y0 + y1) / 2
    half = math.dist(shoe.start, shoe.end) / 2
    ux, uy = (x1 - x0) / (2 * half), (y1 - y0) / (2 * half)
    nx, ny = -uy, ux
    # Centre away from the loop inside, so the shoe is convex towards the chain.
    if (inside[0] - mx) * nx + (inside[1] - my) * ny > 0:
        nx, ny = -nx, -ny
    h = math.sqrt(shoe.radius**2 - half**2)
    cx, cy = mx + h * nx, my + h * ny
    return ShoeArc(
        centre=(cx, cy),
        radius=shoe.radius,
        mid_angle=math.atan2(my - cy, mx - cx),
        half_angle=math.asin(half / shoe.radius),
    )


def guide_arc(g: GuideConfig, angle: float, inside) -> ShoeArc:
    arc = shoe_arc(g.shoe, inside)
    if g.pivot is None or angle == 0.0:
        return arc
    return ShoeArc(
        centre=rotate_about(arc.centre, g.pivot, angle),
        radius=arc.radius,
        mid_angle=arc.mid_angle + angle,
        half_angle=arc.half_angle,
    )


def _tangent(a: Circle, b: Circle, sense: float):
    """Common tangent leaving a towards b; returns (normal angle, pa, pb)."""
    ra = (1.0 if a.inside else -1.0) * sense * a.radius
    rb = (1.0 if b.inside else -1.0) * sense * b.radius
    dx, dy = b.centre[0] - a.centre[0], b.centre[1] - a.centre[1]
    dist = math.hypot(dx, dy)
    q = (ra - rb) / dist
    if abs(q) >= 1:
        raise ConfigError(
            f"drive layout: no common tangent from '{a.name}' to '{b.name}' "
            f"(centres {dist * 1e3:.1f} mm apart, radii {a.radius * 1e3:.1f} and "
            f"{b.radius * 1e3:.1f} mm overlap)"
        )
    nu = math.atan2(dy, dx) - math.acos(q)
    n = (math.cos(nu), math.sin(nu))
    pa = (a.centre[0] + ra * n[0], a.centre[1] + ra * n[1])
    pb = (b.centre[0] + rb * n[0], b.centre[1] + rb * n[1])
    return nu, pa, pb, ra, rb


def _turn(nu_in: float, nu_out: float, rho: float) -> float:
    if rho > 0:
        return (nu_out - nu_in) % (2 * math.pi)
    return -((nu_in - nu_out) % (2 * math.pi))


def belt_path(circles: list[Circle], sense: float):
    """Closed path round circles in travel order. Shoes the taut chain would
    not touch are dropped. Returns (polyline points (n, 2), touched circles,
    per point: on a sprocket arc)."""
    circles = list(circles)
    while True:
        m = len(circles)
        tangents = [_tangent(circles[i], circles[(i + 1) % m], sense) for i in range(m)]
        dropped = False
        for i, c in enumerate(circles):
            if c.inside:
                continue
            nu_in, nu_out = tangents[i - 1][0], tangents[i][0]
            rho = tangents[i][3]
            if rho * _turn(nu_in, nu_out, rho) > math.pi * abs(rho):
                circles.pop(i)
                dropped = True
                break
        if not dropped:
            break
    m = len(circles)
    pts = []
    on_sprocket = []
    for i, c in enumerate(circles):
        nu_in, nu_out = tangents[i - 1][0], tangents[i][0]
        rho = tangents[i][3]
        turn = _turn(nu_in, nu_out, rho)
        n_arc = max(2, int(abs(rho * turn) / PATH_STEP))
        tau = nu_in + turn * np.linspace(0.0, 1.0, n_arc)
        pts.append(
            np.column_stack([c.centre[0] + rho * np.cos(tau), c.centre[1] + rho * np.sin(tau)])
        )
        on_sprocket.append(np.full(n_arc, c.inside))
        pa, pb = tangents[i][1], tangents[i][2]
        n_line = max(2, int(math.dist(pa, pb) / PATH_STEP))
        s = np.linspace(0.0, 1.0, n_line)[1:-1]
        pts.append(np.column_stack([pa[0] + s * (pb[0] - pa[0]), pa[1] + s * (pb[1] - pa[1])]))
        on_sprocket.append(np.zeros(len(s), dtype=bool))
    return np.vstack(pts), circles, np.concatenate(on_sprocket)


class Polyline:
    """A closed polyline parametrised by arc length."""

    def __init__(self, pts: np.ndarray, on_sprocket: np.ndarray | None = None):
        closed = np.vstack([pts, pts[:1]])
        flags = np.zeros(len(pts), bool) if on_sprocket is None else on_sprocket
        self.on_sprocket = np.concatenate([flags, flags[:1]])
        seg = np.hypot(*np.diff(closed, axis=0).T)
        self.s = np.concatenate([[0.0], np.cumsum(seg)])
        self.pts = closed
        self.length = float(self.s[-1])

    def at(self, s: float) -> np.ndarray:
        s = s % self.length
        i = int(np.searchsorted(self.s, s, side="right")) - 1
        i = min(max(i, 0), len(self.s) - 2)
        f = (s - self.s[i]) / (self.s[i + 1] - self.s[i])
        return self.pts[i] * (1 - f) + self.pts[i + 1] * f

    def index(self, s: float) -> int:
        i = int(np.searchsorted(self.s, s % self.length, side="right")) - 1
        return min(max(i, 0), len(self.s) - 2)

    def chord_walk(
        self, s0: float, chord: float, count: int, chord_on_sprocket: float | None = None
    ) -> tuple[np.ndarray, float]:
        """`count` + 1 points from s0 at straight-line spacing `chord`
        (`chord_on_sprocket` from points on a sprocket arc); returns the points
        and the arc position reached by the last."""
        out = [self.at(s0)]
        s = s0
        for _ in range(count):
            q = out[-1]
            step = chord
            if chord_on_sprocket is not None and self.on_sprocket[self.index(s + 1e-9)]:
                step = chord_on_sprocket
            t = s + step
            for _ in range(4):
                d = float(np.hypot(*(self.at(t) - q)))
                t += step - d
            s = t
            out.append(self.at(s))
        return np.array(out), s


@dataclass
class Wrap:
    """The assembled chain: pins, links, sprocket phases, guide angles."""

    pins: np.ndarray  # (n + 1, 2): pin j is the rear pin of link j
    link_x: np.ndarray
    link_y: np.ndarray
    link_angle: np.ndarray
    sprocket_angle: list[float]
    guide_angle: list[float]
    plunger_x: list[float]
    path_length: float
    touched: list[str]
    #: Slide of each sprocket along its slider (empty: as drawn).
    sprocket_slide: list[float] = field(default_factory=list)


def pitch_radius(pitch: float, teeth: int) -> float:
    return pitch / (2 * math.sin(math.pi / teeth))


def seat_radius(cfg: DriveConfig, s) -> float:
    """Radius of the pins of the taut chain on sprocket s. With every joint
    opened by the clearance c the pins are p + c apart, so the chain rides up
    the teeth to where that spacing matches the tooth spacing (as the static
    pre-load confirms)."""
    chain = cfg.chain
    return pitch_radius(chain.pitch + chain.bushing.clearance, s.teeth)


def _circles(cfg: DriveConfig, guide_angles: dict[str, float]):
    inside = interior_point(cfg)
    items = []
    for s in cfg.sprockets:
        r = seat_radius(cfg, s)
        items.append(Circle(s.name, s.centre, r, True))
    for g in cfg.guides:
        arc = guide_arc(g, guide_angles.get(g.name, 0.0), inside)
        # The chain back runs on the shoe: the pitch line is back_offset further in.
        items.append(Circle(g.name, arc.centre, arc.radius + cfg.chain.back_offset, False))
    sense = cfg.sense

    def key(c: Circle) -> float:
        if c.inside:
            px, py = c.centre
        else:
            arc_c = c.centre
            dx, dy = inside[0] - arc_c[0], inside[1] - arc_c[1]
            d = math.hypot(dx, dy)
            px, py = arc_c[0] + dx / d * c.radius, arc_c[1] + dy / d * c.radius
        return sense * math.atan2(py - inside[1], px - inside[0])

    return sorted(items, key=key)


def _walk(cfg: DriveConfig, poly: Polyline):
    """Pins from the driver exit, every joint opened by the clearance (the taut chain)."""
    chain = cfg.chain
    s0 = _driver_exit(cfg, poly)
    pins, s_end = poly.chord_walk(s0, chain.pitch + chain.bushing.clearance, chain.links)
    return pins, s_end - s0 - poly.length


def _closure(cfg: DriveConfig, guide_angles: dict[str, float]):
    """Path, and the arc length by which the chain overshoots the closed path."""
    pts, touched, on_sprocket = belt_path(_circles(cfg, guide_angles), cfg.sense)
    poly = Polyline(pts, on_sprocket)
    return poly, touched, _walk(cfg, poly)[1]


def _driver_exit(cfg: DriveConfig, poly: Polyline) -> float:
    """Arc position where the chain leaves the driver (thesis fig. 12 numbering)."""
    driver = next(s for s in cfg.sprockets if s.driver)
    r_driver = seat_radius(cfg, driver)
    radius = np.hypot(*(poly.pts[:-1] - np.array(driver.centre)).T)
    idx = np.nonzero(np.abs(radius - r_driver) < 1e-7)[0]
    breaks = np.nonzero(np.diff(idx) > 1)[0]
    last = idx[breaks[0]] if len(breaks) else idx[-1]
    return float(poly.s[last])


def tensioned_guide(cfg: DriveConfig) -> GuideConfig | None:
    if not cfg.tensioners:
        return None
    name = cfg.tensioners[0].guide
    return next(g for g in cfg.guides if g.name == name)


def _misfit(cfg: DriveConfig, miss: float) -> str:
    """How far off a chain overshooting its closed path by `miss` [m] is."""
    chain = cfg.chain
    pitch_eff = chain.pitch + chain.bushing.clearance
    fits = round(chain.links - miss / pitch_eff)
    return (
        f"the chain is {abs(miss) * 1e3:.1f} mm too {'long' if miss > 0 else 'short'} "
        f"(about {fits} links would fit)"
    )


def assemble(cfg: DriveConfig) -> Wrap:
    """Initial wrap: the tensioned guide is turned until the chain closes."""
    chain = cfg.chain
    pitch_eff = chain.pitch + chain.bushing.clearance
    guide = tensioned_guide(cfg)
    angles: dict[str, float] = {}
    if guide is None:
        poly, touched, miss = _closure(cfg, angles)
        if abs(miss) > 0.25 * chain.pitch:
            raise ConfigError(
                f"drive: {chain.links} links of {chain.pitch * 1e3:g} mm "
                f"({chain.links * pitch_eff * 1e3:.1f} mm with every joint opened by the "
                f"clearance) do not fit the path ({poly.length * 1e3:.1f} mm): "
                f"{_misfit(cfg, miss)}, and there is no tensioner to take up the difference "
                f"(allowed: within a quarter pitch, {0.25 * chain.pitch * 1e3:.2f} mm)"
            )
    else:
        grid = np.linspace(-GUIDE_SWING, GUIDE_SWING, 21)
        vals = []
        for a in grid:
            try:
                vals.append(_closure(cfg, {guide.name: a})[2])
            except ConfigError:  # turned into a sprocket: no path there
                vals.append(math.nan)
        bracket = None
        for i in range(len(grid) - 1):
            if vals[i] == 0 or vals[i] * vals[i + 1] < 0:
                bracket = (grid[i], grid[i + 1], vals[i])
                break
        if bracket is None:
            found = [v for v in vals if not math.isnan(v)]
            how = (
                f"{_misfit(cfg, min(found, key=abs))} at best"
                if found
                else "no guide angle leaves a path round the sprockets"
            )
            raise ConfigError(
                f"drive: {chain.links} links of {chain.pitch * 1e3:g} mm cannot wrap the "
                f"sprockets with guide '{guide.name}' turned within +-{GUIDE_SWING} rad: "
                f"{how}; change the link count or the sprocket centres"
            )
        a, b, fa = bracket
        for _ in range(40):
            mid = 0.5 * (a + b)
            fm = _closure(cfg, {guide.name: mid})[2]
            if fa * fm <= 0:
                b = mid
            else:
                a, fa = mid, fm
        angles[guide.name] = 0.5 * (a + b)
        poly, touched, miss = _closure(cfg, angles)
    return _place(cfg, poly, touched, angles)


def _place(cfg, poly: Polyline, touched, angles) -> Wrap:
    chain = cfg.chain
    n = chain.links
    pins, _ = _walk(cfg, poly)
    # Spread the closing error (below a pitch) evenly over all joints.
    error = pins[-1] - pins[0]
    pins = pins - np.outer(np.arange(n + 1) / n, error)
    pins[-1] = pins[0]
    centres = 0.5 * (pins[:-1] + pins[1:])
    d = pins[1:] - pins[:-1]
    link_angle = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    sprocket_angle = []
    for s in cfg.sprockets:
        # A tooth at the middle pin of the wrap: seated pins drift off the
        # tooth spacing a little, least so from the middle out.
        rel = pins[:-1] - np.array(s.centre)
        on = np.nonzero(np.abs(np.hypot(*rel.T) - seat_radius(cfg, s)) < 1e-6)[0]
        if len(on) == 0:
            raise ConfigError(f"drive layout: the chain does not wrap sprocket '{s.name}'")
        j = int(on[len(on) // 2]) if np.all(np.diff(on) == 1) else int(on[0])
        sprocket_angle.append(math.atan2(rel[j, 1], rel[j, 0]))
    guide_angle = [angles.get(g.name, 0.0) for g in cfg.guides]
    plunger_x = []
    for t in cfg.tensioners:
        g = next(g for g in cfg.guides if g.name == t.guide)
        (ax, ay), (ox, oy) = t.axis, t.tip_origin
        pad = rotate_about(t.pad, g.pivot, angles.get(g.name, 0.0))
        plunger_x.append((pad[0] - ox) * ax + (pad[1] - oy) * ay)
    return Wrap(
        pins=pins,
        link_x=centres[:, 0],
        link_y=centres[:, 1],
        link_angle=link_angle,
        sprocket_angle=sprocket_angle,
        guide_angle=guide_angle,
        plunger_x=plunger_x,
        path_length=poly.length,
        touched=[c.name for c in touched],
    )
