"""The drive at rest: static equilibrium of the assembled chain, drivers held.

The geometric wrap (`camchain.drive.layout`) seats every pin on R(p + c) with
every joint opened by the clearance; at rest the pins sit lower, the spans
stretch by T/k and the tensioner takes up the difference. Started from that
wrap, Newton's method fails: joints inside their clearance and pins clear of
their flanks leave directions with no stiffness, and the contacts switch as it
steps. So a dynamic relaxation (the core's, velocities damped) first brings
the chain near rest with every contact engaged, and Newton's method on the
free positions (velocities zero and friction off, as in the pre-load's
relaxation: the rest state is the equilibrium of the other forces) finishes
it; it converges when every free state, bodies included, is balanced.
Newton's step solves the sparse Jacobian of the core's state rates,
differenced in column groups that touch disjoint rows. If Newton does not
converge, the relaxation goes on and Newton is tried again, down to
the relaxation's own ending criterion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sparse
from scipy.sparse.linalg import splu

from camchain._core import Simulation, linearisation, state_rates
from camchain.config.drive import DriveConfig
from camchain.drive.layout import Wrap, pitch_radius

#: Velocity damping of the relaxation [1/s] (here and in the pre-load of each
#: run, camchain.drive.run) and its limits. The relaxation is frictionless
#: (contacts and pins, `assembly::relax`), so it tends to the equilibrium of
#: the other forces whatever path led there. It ends when the fastest link is
#: slower than RELAX_SPEED_TOL, where the damping holds at most m rate speed on
#: a link (1.1e-5 N on tw550) and a contact's damping at rest its ceiling times
#: the speed (1.0e-3 N on a pin on tw550's guide law): the spring tw550's span
#: and plunger forces are then the static solve's within 1e-4 relative, a
#: guide's within that or 2.0e-3 N (tests/test_drive_static_solve.py). A
#: state whose residual acceleration is below rate x speed (the static solve's
#: tolerance) is at rest already.
RELAX_RATE = 500.0
RELAX_TIME = 0.5
RELAX_SPEED_TOL = 1e-5
#: Relaxation before each Newton attempt: until the fastest link moves slower
#: than this [m/s] (each further attempt a tenth of it); at most RELAX_TIME
#: and this many steps in all (a drive of absurd stiffness takes a step of ns:
#: the compile must not run it for long before the run is refused).
NEWTON_START_SPEED = 1e-2
RELAX_STEPS = 100_000
#: Newton iterations per attempt; largest step [m] (angles times half a pitch).
NEWTON_ITERATIONS = 16
#: Smallest share of a Newton step the line search tries.
LINE_SEARCH_LEAST = 1e-3
NEWTON_STEP = 1e-4
#: Difference steps of lengths [m] and angles [rad]. A contact that carries
#: less than k h is opened by a step h and its column holds the slope of the
#: open side: at 1e-9 m the tw550 spring tensioner's rest (a link grazing the
#: slack guide's end with 1e-3 N) defeated Newton (review2 R2). Rounding of
#: the positions (1e-17 m, 1e-15 rad) stays 1e-6 of these.
STEP_LENGTH = 1e-11
STEP_ANGLE = 1e-9


@dataclass(frozen=True)
class Rest:
    """The state at rest: positions `q` (the core's layout), how it was found."""

    q: np.ndarray
    names: list[str]
    relaxation_steps: int
    newton_iterations: int
    converged: bool
    #: Largest residual acceleration [m/s^2] of any free state (angles times
    #: their lever, `levers`).
    residual: float


def link_colours(n_links: int, runs: list[set[int]]) -> np.ndarray:
    """Colour of each link so that links of one colour are more than two apart
    round the loop (a link's row sees its neighbours) and no two touch the
    same body (a body's row sees every link on it): greedy colouring."""
    member = [[] for _ in range(n_links)]
    for run in runs:
        for i in run:
            member[i].append(run)
    colour = np.full(n_links, -1)
    for i in range(n_links):
        used = {colour[(i + d) % n_links] for d in (-2, -1, 1, 2)}
        for run in member[i]:
            used.update(colour[j] for j in run)
        colour[i] = next(c for c in range(n_links + 1) if c not in used)
    return colour


def levers(cfg: DriveConfig) -> dict[str, float]:
    """Radius [m] at which each angle of the drive moves the chain: half a
    pitch for a link, the pitch radius for a sprocket, the farthest shoe end
    for a pivoting guide (other states are lengths: 1)."""
    half = cfg.chain.pitch / 2
    out = {f"link_angle[{i}]": half for i in range(cfg.chain.links)}
    for i, s in enumerate(cfg.sprockets):
        out[f"sprocket_angle[{i}]"] = pitch_radius(cfg.chain.pitch, s.teeth)
    for i, g in enumerate(cfg.guides):
        if g.pivot is not None:
            ends = (g.shoe.start, g.shoe.end)
            out[f"guide_angle[{i}]"] = max(math.dist(g.pivot, p) for p in ends)
    return out


class StaticProblem:
    """Residual link and body accelerations at positions x of the free states
    (velocities zero, drivers as in the simulation), and their Jacobian."""

    def __init__(self, sim: Simulation, cfg: DriveConfig):
        n_links, half_pitch = cfg.chain.links, cfg.chain.pitch / 2
        lin = linearisation(sim)
        self.sim = sim
        self.names = list(lin["names"])
        self.q = np.asarray(lin["q"], dtype=float)
        free = np.asarray(lin["free"], dtype=bool) & ~np.asarray(lin["first_order"], dtype=bool)
        self.free = np.flatnonzero(free)
        self.zero = np.zeros_like(self.q)
        angle = np.array(["angle" in self.names[i] for i in self.free])
        self.h = np.where(angle, STEP_ANGLE, STEP_LENGTH)
        #: Step length measure: angles as the arc of half a pitch.
        self.scale = np.where(angle, half_pitch, 1.0)
        #: Residual measure: an angle's acceleration times the radius at which
        #: it moves the chain (`levers`), so every state is judged in m/s^2.
        lever = levers(cfg)
        self.lever = np.array([lever.get(self.names[i], 1.0) for i in self.free])
        self.n_links = n_links
        self.evaluations = 0

    def x(self) -> np.ndarray:
        return self.q[self.free].copy()

    def residual(self, x: np.ndarray) -> np.ndarray:
        self.evaluations += 1
        q = self.q.copy()
        q[self.free] = x
        return state_rates(self.sim, q, self.zero, frictionless=True)[1][self.free]

    def _difference(self, x, r0, columns):
        xp = x.copy()
        xp[columns] += self.h[columns]
        change = self.residual(xp) - r0
        return np.flatnonzero(change), change

    def jacobian(self, x: np.ndarray, r0: np.ndarray) -> sparse.csc_matrix:
        """Forward differences. Each body (sprocket, slider, guide, plunger)
        alone gives its column and the links it touches; the links then go in
        groups of one colour (`link_colours`), one evaluation per group and
        coordinate: a link row belongs to the group's link next to it, a body
        row to the group's link on that body."""
        nl = self.n_links
        rows, cols, vals = [], [], []

        def add(touched, owner, change):
            rows.append(touched)
            cols.append(owner)
            vals.append(change[touched] / self.h[owner])

        on_body = {}
        for c in range(3 * nl, len(x)):
            touched, change = self._difference(x, r0, [c])
            on_body[c] = set((touched[touched < 3 * nl] % nl).tolist())
            add(touched, np.full(len(touched), c), change)
        colour = link_colours(nl, list(on_body.values()))
        for k in range(colour.max() + 1):
            links = np.flatnonzero(colour == k)
            nearest = np.full(nl, -1)  # the group's link at or next to each link
            for i in links:
                nearest[[(i - 1) % nl, i, (i + 1) % nl]] = i
            for block in range(3):
                touched, change = self._difference(x, r0, block * nl + links)
                owner = np.full(len(touched), -1)
                is_link = touched < 3 * nl
                owner[is_link] = nearest[touched[is_link] % nl]
                for j in np.flatnonzero(~is_link):
                    hit = [i for i in links if i in on_body.get(touched[j], ())]
                    owner[j] = hit[0] if hit else -1
                keep = owner >= 0
                add(touched[keep], block * nl + owner[keep], change)
        n = len(x)
        return sparse.csc_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
        )

    def largest_residual(self, r: np.ndarray) -> float:
        """Largest residual acceleration [m/s^2] of any free state: links,
        sprockets, sliders, guides and plungers (angles times their lever)."""
        return float(np.abs(r * self.lever).max())

    def newton(self, x: np.ndarray, tol: float) -> tuple[np.ndarray, int, bool]:
        """Newton's method from x, converged when the largest residual
        acceleration (`largest_residual`) is below `tol`. Steps are capped at
        NEWTON_STEP and halved until they lower the residual measured as each
        state's distance from its own equilibrium (residual over the
        Jacobian's diagonal): contacts that switch on and off would otherwise
        send it round in a cycle."""
        r = self.residual(x)
        for it in range(NEWTON_ITERATIONS):
            if self.largest_residual(r) < tol:
                return x, it, True
            jac = self.jacobian(x, r)
            try:
                dx = splu(jac).solve(-r)
            except RuntimeError:  # singular: a direction without stiffness
                return x, it, False
            big = float(np.abs(dx * self.scale).max())
            if not math.isfinite(big):
                return x, it, False
            dx *= min(1.0, NEWTON_STEP / big)
            weight = self.scale / np.maximum(np.abs(jac.diagonal()), 1e-300)
            start = float(np.linalg.norm(weight * r))
            share = 1.0
            while True:
                trial = self.residual(x + share * dx)
                if np.linalg.norm(weight * trial) < (1 - 1e-4 * share) * start:
                    break
                if share < LINE_SEARCH_LEAST:
                    break
                share /= 2
            x, r = x + share * dx, trial
        return x, NEWTON_ITERATIONS, self.largest_residual(r) < tol


def rest_state(sim: Simulation, cfg: DriveConfig) -> Rest:
    """Bring `sim` (drivers held) to rest from its current state: relaxation
    towards rest, then Newton's method; after each failed attempt the
    relaxation goes ten times slower before Newton is tried again. Not
    converged, it is the relaxation's state where it stopped. The simulation
    is left at the state returned, velocities zero."""
    tol = RELAX_RATE * RELAX_SPEED_TOL
    budget = min(int(RELAX_TIME / sim.dt), RELAX_STEPS)
    steps = iterations = 0
    speed = NEWTON_START_SPEED
    while True:
        taken, _, _ = sim.relax(RELAX_RATE, budget - steps, max(speed, RELAX_SPEED_TOL))
        steps += taken
        problem = StaticProblem(sim, cfg)
        if sim.status != "running":  # diverged: the run reports it
            x, converged = problem.x(), False
            break
        x, its, converged = problem.newton(problem.x(), tol)
        iterations += its
        if converged or speed <= RELAX_SPEED_TOL or steps >= budget:
            break
        speed /= 10
    if not converged:
        x = problem.x()
    residual = problem.largest_residual(problem.residual(x))
    q = problem.q.copy()
    q[problem.free] = x
    return Rest(q, problem.names, steps, iterations, converged, residual)


def wrap_at_rest(wrap: Wrap, rest: Rest, pitch: float) -> Wrap:
    """The wrap with every position of the rest state."""

    def block(name: str) -> np.ndarray:
        return rest.q[[k.startswith(name + "[") for k in rest.names]]

    x, y, angle = block("link_x"), block("link_y"), block("link_angle")
    rear = np.column_stack([x - 0.5 * pitch * np.cos(angle), y - 0.5 * pitch * np.sin(angle)])
    return replace(
        wrap,
        pins=np.vstack([rear, rear[:1]]),
        link_x=x,
        link_y=y,
        link_angle=angle,
        sprocket_angle=block("sprocket_angle").tolist(),
        guide_angle=block("guide_angle").tolist(),
        plunger_x=block("plunger_x").tolist(),
        sprocket_slide=block("sprocket_slide").tolist(),
    )


def rest_note(rest: Rest) -> str:
    if rest.converged:
        return (
            f"assembled at rest: {rest.relaxation_steps} relaxation steps, "
            f"{rest.newton_iterations} Newton iterations"
        )
    return (
        f"assembled near rest: the static solve did not converge in "
        f"{rest.relaxation_steps} relaxation steps and {rest.newton_iterations} Newton "
        "iterations; the pre-load of each run relaxes on"
    )
