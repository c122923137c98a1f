"""Examples are importable scripts; their key numbers are pinned here."""

import importlib.util
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def load_example(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_torque_sc400_example():
    out = load_example("torque_sc400").main()
    assert out["rms_Nm"] == pytest.approx([5.335, 5.310, 5.515], abs=1e-3)
    assert out["float_speed_rpm"] == pytest.approx(10106.5, abs=0.5)
    assert out["hertz_max_MPa"] == pytest.approx(1055.9, abs=0.1)
