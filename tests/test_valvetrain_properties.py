"""Property-based checks over random valid rocker geometries and lift shapes."""

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from camchain.valvetrain.analysis import cam_grid, camshaft_tables, contact_force
from camchain.valvetrain.camshaft import Camshaft, Lobe
from camchain.valvetrain.lift import BezierLift
from camchain.valvetrain.rocker import GeometryError, RollerRocker
from test_valvetrain_physics import follow_roller_back


@st.composite
def rocker_camshafts(draw):
    side = draw(st.sampled_from([-1.0, 1.0]))
    dist = draw(st.floats(30e-3, 42e-3))
    angle = draw(st.floats(np.deg2rad(35), np.deg2rad(60)))
    pivot = np.array([side * dist * np.cos(angle), dist * np.sin(angle)])
    rb = draw(st.floats(12e-3, 18e-3))
    roller = draw(st.floats(6e-3, 10e-3))
    roller_arm = draw(st.floats(20e-3, 30e-3))
    tip_arm = draw(st.floats(26e-3, 40e-3))
    max_lift = draw(st.floats(5e-3, 10e-3))
    inner = draw(st.lists(st.floats(0.3, 1.0), min_size=5, max_size=9))
    shape = np.concatenate([np.zeros(4), inner, np.zeros(4)])
    duration = np.deg2rad(draw(st.floats(125, 160)))  # cam degrees
    rotation = draw(st.sampled_from([-1.0, 1.0]))
    try:
        follower = RollerRocker.place(
            pivot=pivot,
            roller_arm=roller_arm,
            tip_arm=tip_arm,
            roller_radius=roller,
            roller_width=10e-3,
            base_circle_radius=rb,
            valve_inclination=np.deg2rad(draw(st.floats(0, 25))),
            max_lift=max_lift,
            inertia=draw(st.floats(1e-5, 6e-5)),
        )
    except GeometryError:
        assume(False)
    lift = BezierLift(shape * max_lift / shape.max(), draw(st.floats(0, 2 * np.pi)), duration)
    lobe = Lobe(
        name="lobe",
        kind="inlet",
        cylinder=1,
        copies=1,
        lift=lift,
        follower=follower,
        mass=draw(st.floats(0.03, 0.1)),
        rate=draw(st.floats(3e4, 1e5)),
        preload_length=draw(st.floats(2e-3, 8e-3)),
        contact_modulus=1.15e11,
        rotation=rotation,
        max_lift_angle=0.0,
    )
    return Camshaft(
        name="cam",
        rotation=rotation,
        base_circle_radius=rb,
        inertia=0.0,
        bearing_friction=0.0,
        bearing_viscous=0.0,
        allowable_hertz=1.2e9,
        min_convex_radius=1e-3,
        min_concave_radius=1e-2,
        max_pressure_angle=0.6,
        lobes=(lobe,),
        crank_to_cam_ratio=2.0,
    )


def _valid(cam, tables):
    resp = tables.responses[0]
    pitch = resp.profile_radius + resp.follower_radius
    ok_profile = np.all(resp.profile_radius[pitch > 0] > 1e-3)
    return ok_profile and np.max(resp.pressure_angle) < np.deg2rad(45)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rocker_camshafts(), st.floats(200.0, 600.0))
def test_power_balance_random_geometry(cam, omega):
    try:
        tables = camshaft_tables(cam, cam_grid(720))
    except GeometryError:
        assume(False)
    resp = tables.responses[0]
    t_energy = tables.spring_torque + omega**2 * tables.inertial_coefficient
    fc = contact_force(resp, omega)[0]
    t_contact = fc * resp.moment_arm
    # A spring-loaded valve train pushes: at low speed the cam never has to pull.
    slow = contact_force(resp, 50.0)[0]
    assert np.all(slow[tables.lifts[0].loaded] > 0.0)
    np.testing.assert_allclose(t_contact, t_energy, atol=1e-9 * np.abs(t_energy).max())


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rocker_camshafts())
def test_profile_round_trip_random_geometry(cam):
    theta = cam_grid(3000)
    try:
        tables = camshaft_tables(cam, theta)
    except GeometryError:
        assume(False)
    assume(_valid(cam, tables))
    resp, lift = tables.responses[0], tables.lifts[0]
    recovered = follow_roller_back(cam.lobes[0], resp.profile_x, resp.profile_y, theta[::60])
    np.testing.assert_allclose(recovered, lift.s[::60], atol=5e-7)
