"""Typed stub of the Rust extension camchain._core."""

from typing import final

import numpy as np
import numpy.typing as npt

__all__ = ["RECORDED_FIELDS", "Simulation", "__version__", "linearisation", "state_rates"]

__version__: str
#: The recorded fields of a run: dicts with name, unit, long_name, dim
#: ('joint', 'link', 'sprocket', 'guide', 'tensioner') and sampling
#: ('instant' or 'mean' over each sample interval).
RECORDED_FIELDS: list[dict[str, str]]

@final
class Simulation:
    """A compiled chain-drive model (camchain-core) with its state, step and recorder."""

    def __new__(
        cls, spec_json: str, dt: float | None = None, safety: float | None = None
    ) -> Simulation:
        """Build from the JSON model spec (SI). Raises ValueError for a bad spec."""

    @property
    def dt(self) -> float: ...
    @property
    def dt_reason(self) -> str: ...
    @property
    def dt_limit(self) -> float: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def n_links(self) -> int: ...
    @property
    def pitch_radii(self) -> list[float]: ...
    @property
    def status(self) -> str:
        """'running' or 'diverged'."""
    @property
    def diagnostic(self) -> str | None:
        """What diverged, where and when; None while running."""
    def set_recording(self, every: int, start_time: float) -> None: ...
    def relax(
        self, damping_rate: float, max_steps: int, speed_tol: float
    ) -> tuple[int, float, bool]:
        """Static pre-load: (steps, max link speed [m/s], converged)."""
    def set_belt_velocity(self) -> None: ...
    def run(self, n_steps: int) -> int:
        """Run up to n steps (GIL released); returns the steps taken."""
    def energy(self) -> float: ...
    def state(self) -> dict[str, npt.NDArray[np.float64] | float]:
        """Every recorded field at the current state (1-D arrays) and the time."""
    def set_links(
        self,
        x: list[float],
        y: list[float],
        angle: list[float],
        vx: list[float] | None = None,
        vy: list[float] | None = None,
        omega: list[float] | None = None,
    ) -> None: ...
    def records(self) -> dict[str, npt.NDArray[np.float64]]:
        """time (n,) and every recorded field as an (n, elements) array."""

def linearisation(sim: Simulation) -> dict[str, npt.NDArray[np.float64] | list]:
    """The current state: q, v, the name of every entry ('link_x[3]'), which
    entries move freely (free) and which are first-order states (first_order)."""

def state_rates(
    sim: Simulation,
    q: npt.NDArray[np.float64],
    v: npt.NDArray[np.float64],
    frictionless: bool = False,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(dq/dt, dv/dt) at positions q and velocities v, without contact and pin
    friction if `frictionless` (the simulation is left there)."""
