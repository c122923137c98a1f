"""tw550 timing drive at 1000 and 6000 crank rpm, loaded by the valve-train
tables of its own camshafts (DESIGN.md 7.2, thesis fig. 12): chain tension,
tensioner force, cam speed fluctuation and timing error.

    .venv/bin/python examples/chain_drive_tw550.py [OUT_DIR]
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from camchain.drive import compile_engine_drive, save, simulate, summary
from camchain.engine import load

SPEEDS_RPM = (1000.0, 6000.0)


def tw550_model():
    """The tw550 drive (its engine's [drive] table) loaded by the valve-train
    tables of its own camshafts."""
    return compile_engine_drive(load("tw550"))


def main(out_dir: str | None = None, crank_revs: float = 2.0) -> dict[float, dict]:
    model = tw550_model()
    results = {}
    for rpm in SPEEDS_RPM:
        ds = simulate(model, crank_revs=crank_revs, rpm=rpm, settle_time=0.03, progress=True)
        s = summary(ds, model)
        results[rpm] = s
        print(
            f"{rpm:6.0f} rpm: tension peak {s['tension_peak']:6.1f} N, RMS "
            f"{s['tension_rms']:6.1f} N; plunger force max {s['plunger_force_max']:6.1f} N; "
            f"inlet cam speed swing {s['speed_fluctuation_inlet'] * 30 / math.pi:5.1f} "
            f"rpm, timing error range {math.degrees(s['timing_error_range_inlet']):4.2f} deg"
        )
        if out_dir is not None:
            Path(out_dir).mkdir(parents=True, exist_ok=True)
            save(ds, Path(out_dir) / f"tw550_drive_{rpm:.0f}rpm.nc")
    return results


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
