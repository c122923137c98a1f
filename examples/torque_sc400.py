"""Camshaft torque of the sc400 at three speeds, from Python.

Run: ``.venv/bin/python examples/torque_sc400.py``. Its key numbers are pinned in
``tests/test_examples.py``.
"""

import camchain


def main() -> dict:
    engine = camchain.load("sc400")
    (cam,) = camchain.analyse(engine, speeds_rpm=[4000, 6000, 8000])
    s = cam.summary
    for rpm, rms, p1, p2 in zip(s.speeds_rpm, s.rms_Nm, s.peak1_Nm, s.peak2_Nm, strict=True):
        print(f"{rpm:6.0f} rpm  RMS {rms:6.3f} N m  peak1 {p1:6.3f} N m  peak2 {p2:6.3f} N m")
    print(
        f"valve-float speed {s.float_speed_rpm:.0f} rpm, max Hertz {max(s.hertz_max_MPa):.0f} MPa"
    )
    return {
        "rms_Nm": s.rms_Nm,
        "float_speed_rpm": s.float_speed_rpm,
        "hertz_max_MPa": max(s.hertz_max_MPa),
    }


if __name__ == "__main__":
    main()
