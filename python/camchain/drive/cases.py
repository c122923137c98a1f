"""Reference drives: the tw550 timing drive (DESIGN.md 7.2) and a plain
two-sprocket drive for closed-form checks."""

from __future__ import annotations

import tomllib

from camchain.config.drive import DriveConfig, load_drive

#: tw550 drive (DESIGN.md 7.2). Changes from the table, to make it consistent:
#: - cam sprockets 100 mm apart, not 89 mm: two 48-tooth sprockets (pitch
#:   radius 48.5 mm) 89 mm apart would overlap;
#: - cam centres at y = 244.43 mm, not 255 mm, so that 132 links wrap the
#:   sprockets with little slack; the slack guide is drawn where the static
#:   pre-load puts it, so the plunger sits mid-stroke (6 of 12 mm) at rest;
#: - slack shoe 170 mm long, pivot at (-48.9, 42.1) mm: a 200 mm shoe on the
#:   slack span would reach into the inlet sprocket;
#: - tensioner as plain springs + damper (the hydraulic chamber comes later).
TW550_DRIVE_TOML = """
crank_rotation = "cw"
gravity = [0.0, -9.81]

[chain]
kind = "silent"
pitch = "6.35 mm"
links = 132
link_mass = "2.2 g"
plate_height = "6.6 mm"
back_offset = "2.0 mm"
flank_angle = "30 deg"

[chain.bushing]
stiffness = "5e7 N/m"
clearance = "0.02 mm"
damping = "50 N s/m"

[[sprockets]]
name = "crank"
teeth = 24
centre = ["0 mm", "0 mm"]
driver = true

[[sprockets]]
name = "inlet"
teeth = 48
centre = ["-50 mm", "244.43 mm"]
inertia = "2.0e-4 kg m^2"
friction_torque = "0.1 N m"

[[sprockets]]
name = "exhaust"
teeth = 48
centre = ["50 mm", "244.43 mm"]
inertia = "2.0e-4 kg m^2"
friction_torque = "0.1 N m"

[[guides]]
name = "slack_guide"
pivot = ["-48.881 mm", "42.054 mm"]
mass = "60 g"
inertia = "4e-4 kg m^2"

[guides.shoe]
start = ["-41.177 mm", "44.211 mm"]
end = ["-87.012 mm", "207.916 mm"]
radius = "600 mm"

[[guides]]
name = "tight_guide"

[guides.shoe]
start = ["98.379 mm", "212.950 mm"]
end = ["45.976 mm", "42.950 mm"]
radius = "800 mm"

[[tensioners]]
name = "tensioner"
guide = "slack_guide"
pad = ["-87.398 mm", "187.039 mm"]
axis_angle = "17.132 deg"
installed_extension = "6 mm"
mass = "15 g"
stroke = "12 mm"
damping = "20 N s/m"
springs = [{ preload = "30 N", rate = "2.0 N/mm" }, { preload = "10 N", rate = "0.8 N/mm" }]

[tooth_contact]
stiffness = 1e8
restitution = 0.8
friction = 0.1

[guide_contact]
stiffness = 1e8
restitution = 0.8
friction = 0.1

[run]
crank_speed = "6000 rpm"
"""


def tw550_drive(**run) -> DriveConfig:
    data = tomllib.loads(TW550_DRIVE_TOML)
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
