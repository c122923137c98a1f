"""Reference drives: the tw550 timing drive (DESIGN.md 7.2) and a plain
two-sprocket drive for closed-form checks."""

from __future__ import annotations

import tomllib

from camchain.config.drive import DriveConfig, load_drive

#: Bearing friction that stands in for the valve trains of the cam sprockets.
CAM_FRICTION = "0.1 N m"


def tw550_drive_data() -> dict:
    """The ``[drive]`` section of the built-in tw550 engine (its changes from
    DESIGN.md 7.2 are noted there), with each cam sprocket's valve-train load
    replaced by bearing friction: the drive alone, for tests of the chain."""
    from importlib import resources

    text = (resources.files("camchain.config.engines") / "tw550.toml").read_text()
    data = tomllib.loads(text)["drive"]
    for sprocket in data["sprockets"]:
        if sprocket.pop("load", None) is not None:
            sprocket["friction_torque"] = CAM_FRICTION
    return data


def tw550_drive(**run) -> DriveConfig:
    data = tw550_drive_data()
    data["run"].update(run)
    return load_drive(data, "tw550 drive")


def two_sprocket_drive(
    teeth: int = 18,
    links: int = 40,
    rpm: float = 1000.0,
    load_torque: str | None = None,
    tensioned: bool = False,
    slider_force: str = "400 N",
    **run,
) -> DriveConfig:
    """Driver and one free sprocket of equal size, centres on the y axis at the
    distance where `links` links wrap exactly (so the chain is just taut)."""
    pitch = 6.35e-3
    c = pitch + 20e-6
    # Half the chain on each sprocket arc (teeth/2 links each), the rest in two spans.
    span_links = (links - teeth) / 2
    centre_distance = span_links * c
    data = {
        "crank_rotation": "ccw",
        "gravity": [0.0, 0.0],
        "chain": {
            "kind": "silent",
            "pitch": "6.35 mm",
            "links": links,
            "link_mass": "2.2 g",
            "plate_height": "6.6 mm",
            "back_offset": "2.0 mm",
            "bushing": {"stiffness": "5e7 N/m", "clearance": "0.02 mm", "damping": "50 N s/m"},
        },
        "sprockets": [
            {"name": "driver", "teeth": teeth, "centre": ["0 mm", "0 mm"], "driver": True},
            {
                "name": "driven",
                "teeth": teeth,
                "centre": ["0 mm", f"{centre_distance * 1e3!r} mm"],
                "inertia": "2e-4 kg m^2",
                "viscous_torque": "1e-4 N m s",
            },
        ],
        "run": {"crank_speed": f"{rpm} rpm", **run},
    }
    if load_torque is not None:
        data["sprockets"][1]["load"] = {"kind": "constant", "torque": load_torque}
    if tensioned:
        # Driven sprocket on a slider pushed away from the driver: span tensions
        # sum to the spring force.
        data["sprockets"][1]["slider"] = {
            "axis_angle": "90 deg",
            "mass": "0.5 kg",
            "stiffness": "20 N/mm",
            "preload": slider_force,
            "damping": "200 N s/m",
        }
    return load_drive(data, "two-sprocket drive")
