"""Open strands of chain links for bench tests, simulated by the Rust core.

A strand of n links from the drive's chain: link 0's rear pin bushed to a
ground anchor at the origin, an optional constant force on the last link's
front pin, gravity. The tensile test pulls it straight along x; the pendulum
test lets it swing from the anchor. The model spec is built in ONE function,
`strand_spec`, so the core's spec format changes in one place.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

#: Dynamic relaxation of a static test: velocity damping rate [1/s], steps, speed tolerance.
RELAX_RATE = 2e4
RELAX_STEPS = 400_000
RELAX_SPEED_TOL = 1e-9


@dataclass(frozen=True)
class Bushing:
    """Bushing parameters of a strand (SI); smoothing is the band half-width."""

    stiffness: float
    clearance: float
    smoothing: float
    damping: float
    rot_stiffness: float = 0.0
    rot_damping: float = 0.0

    @classmethod
    def of(cls, chain) -> Bushing:
        b = chain.bushing
        h = b.smoothing if b.smoothing is not None else b.clearance / 4
        return cls(b.stiffness, b.clearance, h, b.damping, b.rot_stiffness, b.rot_damping)


def strand_spec(
    chain,
    n_links: int,
    bushing: Bushing,
    link_x: np.ndarray,
    link_y: np.ndarray,
    link_angle: np.ndarray,
    end_force: tuple[float, float] = (0.0, 0.0),
    gravity: tuple[float, float] = (0.0, 0.0),
) -> dict:
    """Core model spec (SI) of an open strand anchored at the origin."""
    contact = {
        "normal": {"kind": "hunt_crossley", "stiffness": 1e8, "exponent": 1.0, "restitution": 1.0}
    }
    return {
        "chain": {
            "n_links": n_links,
            "pitch": chain.pitch,
            "link_mass": chain.link_mass,
            "link_inertia": chain.inertia,
            "closed": False,
            "anchor": [0.0, 0.0],
            "end_force": [float(end_force[0]), float(end_force[1])],
            "shape": {
                "kind": "silent",
                "flank_angle": chain.flank_angle,
                "back_offset": chain.back_offset,
                "back_half_length": chain.pitch / 2,
                "flank_t_min": chain.flank_start,
                "flank_t_max": chain.flank_length_end,
            },
            "bushing": {
                "stiffness": bushing.stiffness,
                "clearance": bushing.clearance,
                "damping": bushing.damping,
                "smoothing": bushing.smoothing,
                "rot_stiffness": bushing.rot_stiffness,
                "rot_damping": bushing.rot_damping,
            },
        },
        "travel_sense": 1.0,
        "gravity": [float(gravity[0]), float(gravity[1])],
        # No sprockets or guides: the contact laws are required but unused.
        "tooth_contact": contact,
        "guide_contact": contact,
        "plunger_contact": contact,
        "initial": {
            "link_x": [float(v) for v in link_x],
            "link_y": [float(v) for v in link_y],
            "link_angle": [float(v) for v in link_angle],
            "sprocket_angle": [],
        },
    }


def _straight(chain, n_links: int, angle: float, joint_gap: float):
    """Link centres of a straight strand leaving the anchor at `angle`."""
    along = (np.arange(n_links) + 0.5) * (chain.pitch + joint_gap) + joint_gap / 2
    return along * math.cos(angle), along * math.sin(angle), np.full(n_links, angle)


def _simulation(spec: dict):
    from camchain._core import Simulation

    return Simulation(json.dumps(spec))


def tensile_elongation(chain, n_links: int, bushing: Bushing, forces: np.ndarray) -> np.ndarray:
    """Static elongation [m] of the strand (front pin of the last link beyond
    n pitches from the anchor) under each end force [N] along the strand."""
    out = np.empty(len(forces))
    for i, force in enumerate(forces):
        gap = bushing.clearance + force / bushing.stiffness  # start near the answer
        x, y, a = _straight(chain, n_links, 0.0, gap)
        sim = _simulation(strand_spec(chain, n_links, bushing, x, y, a, end_force=(force, 0.0)))
        sim.relax(RELAX_RATE, RELAX_STEPS, RELAX_SPEED_TOL)
        # Pulled along its own axis the strand stays straight on y = 0 with
        # every link at angle 0: the front pin is half a pitch ahead of the centre.
        front = sim.state()["link_x"][-1] + chain.pitch / 2
        out[i] = front - n_links * chain.pitch
    return out


def _free_end(chain, x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Front pin of the last link, half a pitch beyond its centre along the
    line from the previous link's centre (the state carries no link angles;
    the error is of order the bend between the last two links, squared)."""
    dx, dy = x[-1] - x[-2], y[-1] - y[-2]
    half = chain.pitch / 2 / math.hypot(dx, dy)
    return x[-1] + half * dx, y[-1] + half * dy


def pendulum_swing(
    chain,
    n_links: int,
    bushing: Bushing,
    release_angle: float,
    times: np.ndarray,
    gravity: float = 9.81,
) -> np.ndarray:
    """Angle from the vertical [rad] of the line anchor -> free end of a
    strand released at rest, straight, at `release_angle`, sampled at `times`
    [s] (from the release; linear interpolation of 1 ms samples)."""
    down = release_angle - math.pi / 2
    x, y, a = _straight(chain, n_links, down, bushing.clearance)
    sim = _simulation(strand_spec(chain, n_links, bushing, x, y, a, gravity=(0.0, -gravity)))
    sample = 1e-3
    every = max(1, round(min(sample, np.min(np.diff(times), initial=sample)) / sim.dt))
    t, angle = [], []
    while True:
        st = sim.state()
        tip_x, tip_y = _free_end(chain, st["link_x"], st["link_y"])
        t.append(sim.time)
        angle.append(math.atan2(tip_x, -tip_y))
        if sim.time > times[-1]:
            break
        if sim.run(every) < every:
            raise RuntimeError(f"pendulum strand diverged: {sim.diagnostic}")
    return np.interp(times, t, np.unwrap(angle))
