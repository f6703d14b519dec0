"""The lift zone's clearance: closed-form cases, a brute-force oracle, and the arm's links."""

from __future__ import annotations

import math

import numpy as np
import pytest

from youbot_cell.zone import Clearance, LiftZone, RobotOutline, arm_skeleton_xy, clearance
from youbot_core.errors import InputError
from youbot_core.model import (
    ARM_X_OFFSET,
    FOOTPRINT_LENGTH,
    FOOTPRINT_WIDTH,
    FOREARM,
    HAND,
    SHOULDER_Z_0,
    T_B0,
    UPPER_ARM,
    arm_fk,
    arm_joint_points,
    end_effector_pose,
)

RNG_SEED = 20261216
MARGIN = 0.05
OUTLINE = RobotOutline(link_margin_m=MARGIN)
#: x of {e} in {b} with the arm straight up (m).
HOME_REACH = T_B0[0, 3] + ARM_X_OFFSET


def config(phi: float = 0.0, x: float = 0.0, y: float = 0.0, arm=(0.0, 0.0, 0.0, 0.0, 0.0)) -> np.ndarray:
    return np.concatenate([[phi, x, y], arm, np.zeros(4)])


# --- the arm's skeleton ------------------------------------------------------------------------


def test_arm_joint_points_keep_the_link_lengths_and_end_at_the_end_effector() -> None:
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(50):
        thetas = rng.uniform(-math.pi, math.pi, 5)
        points = arm_joint_points(thetas)
        links = np.linalg.norm(np.diff(points, axis=0), axis=1)
        assert links == pytest.approx([math.hypot(ARM_X_OFFSET, SHOULDER_Z_0), UPPER_ARM, FOREARM, HAND], abs=1e-12)
        assert points[-1] == pytest.approx(arm_fk(thetas)[:3, 3], abs=1e-12)
        # The wrist lies HAND behind {e} along its approach axis z_e.
        assert points[3] == pytest.approx(arm_fk(thetas)[:3, 3] - HAND * arm_fk(thetas)[:3, 2], abs=1e-12)


def test_the_skeleton_in_the_floor_frame_ends_under_the_end_effector() -> None:
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(50):
        q = config(rng.uniform(-math.pi, math.pi), *rng.uniform(-2, 2, 2), arm=rng.uniform(-2, 2, 5))
        assert arm_skeleton_xy(q)[-1] == pytest.approx(end_effector_pose(q)[:2, 3], abs=1e-12)


# --- closed-form cases -------------------------------------------------------------------------


@pytest.mark.parametrize("distance", [0.5, 1.0, 2.5])
def test_lift_ahead_of_the_robot(distance: float) -> None:
    zone = LiftZone((distance, 0.0), 0.3)
    c = clearance(config(), zone, OUTLINE)
    assert c.base_m == pytest.approx(distance - FOOTPRINT_LENGTH / 2 - 0.3, abs=1e-12)
    assert c.arm_m == pytest.approx(distance - HOME_REACH - MARGIN - 0.3, abs=1e-12)


@pytest.mark.parametrize("distance", [0.5, 1.0])
def test_lift_beside_the_robot_and_the_robot_turned_towards_it(distance: float) -> None:
    zone = LiftZone((0.0, distance), 0.2)
    side = clearance(config(), zone, OUTLINE)
    assert side.base_m == pytest.approx(distance - FOOTPRINT_WIDTH / 2 - 0.2, abs=1e-12)
    # The arm's nearest point is its base, at (0.1662, 0).
    assert side.arm_m == pytest.approx(math.hypot(T_B0[0, 3], distance) - MARGIN - 0.2, abs=1e-12)
    turned = clearance(config(phi=math.pi / 2), zone, OUTLINE)
    assert turned.base_m == pytest.approx(distance - FOOTPRINT_LENGTH / 2 - 0.2, abs=1e-12)
    assert turned.arm_m == pytest.approx(distance - HOME_REACH - MARGIN - 0.2, abs=1e-12)


def test_a_corner_of_the_base_is_nearer_than_its_sides() -> None:
    a, b = FOOTPRINT_LENGTH / 2, FOOTPRINT_WIDTH / 2
    zone = LiftZone((a + 0.3, -(b + 0.4)), 0.25)
    assert clearance(config(), zone, OUTLINE).base_m == pytest.approx(0.5 - 0.25, abs=1e-12)


def test_the_arm_reaching_over_the_platform_is_inside_while_the_base_is_outside() -> None:
    """Arm stretched forward horizontally (θ2 = −π/2): {e} is 0.1992 + 0.5076 m ahead of {b}."""
    reach = HOME_REACH + UPPER_ARM + FOREARM + HAND
    q = config(arm=(0.0, -math.pi / 2, 0.0, 0.0, 0.0))
    zone = LiftZone((reach + 0.1, 0.0), 0.2)
    c = clearance(q, zone, OUTLINE)
    assert c.base_m == pytest.approx(reach + 0.1 - FOOTPRINT_LENGTH / 2 - 0.2, abs=1e-12) and c.base_m > 0
    assert c.arm_m == pytest.approx(0.1 - MARGIN - 0.2, abs=1e-12)
    assert not c.outside and c.robot_m == c.arm_m


def test_a_link_crossing_the_zone_counts_even_when_every_joint_point_is_outside() -> None:
    """The zone sits beside the middle of the stretched forearm: every joint point is further
    than R from the axis, the link itself is not."""
    q = config(arm=(0.0, -math.pi / 2, 0.0, 0.0, 0.0))
    skeleton = arm_skeleton_xy(q)
    middle = (skeleton[2] + skeleton[3]) / 2
    zone = LiftZone((float(middle[0]), 0.09), 0.05)
    assert min(np.hypot(*(p - zone.axis_xy)) for p in skeleton) > zone.radius_m + MARGIN
    c = clearance(q, zone, OUTLINE)
    assert c.arm_m == pytest.approx(0.09 - MARGIN - 0.05, abs=1e-12)
    assert not c.outside


def test_on_the_wall_counts_as_inside() -> None:
    zone = LiftZone((1.0, 0.0), 1.0 - FOOTPRINT_LENGTH / 2)
    c = clearance(config(), zone, OUTLINE)
    assert c.base_m == pytest.approx(0.0, abs=1e-15)
    assert Clearance(0.0, 1.0).outside is False and Clearance(1e-12, 1.0).outside is True


# --- an independent oracle: brute force over sampled points --------------------------------------


def sampled_clearance(q: np.ndarray, zone: LiftZone, samples: int = 4001) -> tuple[float, float]:
    """Samples the base's filled footprint and the arm's segments, straight from
    end_effector_pose-independent geometry: the chassis pose and arm_joint_points."""
    phi, x, y = q[:3]
    rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    u = np.linspace(-1.0, 1.0, 201)
    gx, gy = np.meshgrid(u * FOOTPRINT_LENGTH / 2, u * FOOTPRINT_WIDTH / 2)
    base = (rot @ np.vstack([gx.ravel(), gy.ravel()])).T + [x, y]
    points0 = arm_joint_points(q[3:8]) + T_B0[:3, 3]
    t = np.linspace(0.0, 1.0, samples)[:, None]
    arm_b = np.vstack([a + t * (b - a) for a, b in zip(points0[:-1], points0[1:])])[:, :2]
    arm = (rot @ arm_b.T).T + [x, y]
    axis = np.asarray(zone.axis_xy)
    return (float(np.min(np.linalg.norm(base - axis, axis=1))) - zone.radius_m,
            float(np.min(np.linalg.norm(arm - axis, axis=1))) - MARGIN - zone.radius_m)


def test_clearance_agrees_with_a_sampled_oracle_on_random_poses() -> None:
    rng = np.random.default_rng(RNG_SEED + 2)
    for _ in range(40):
        q = config(rng.uniform(-math.pi, math.pi), *rng.uniform(-1, 1, 2), arm=rng.uniform(-2.5, 2.5, 5))
        zone = LiftZone(tuple(rng.uniform(-1.5, 1.5, 2)), float(rng.uniform(0.05, 0.5)))
        base, arm = sampled_clearance(q, zone)
        c = clearance(q, zone, OUTLINE)
        # Sampling only overestimates a distance, by at most half a grid diagonal (base: 0.0018 m).
        assert base - 0.004 <= c.base_m <= base + 1e-12
        assert arm - 0.001 <= c.arm_m <= arm + 1e-12


# --- bad input ---------------------------------------------------------------------------------


@pytest.mark.parametrize("radius", [0.0, -0.1, math.nan, math.inf])
def test_a_zone_needs_a_positive_radius(radius: float) -> None:
    with pytest.raises(InputError, match="radius must be > 0 m"):
        LiftZone((0.0, 0.0), radius)


def test_a_zone_needs_a_finite_axis() -> None:
    with pytest.raises(InputError, match="two finite coordinates"):
        LiftZone((0.0, math.nan), 0.3)
    with pytest.raises(InputError, match="two finite coordinates"):
        LiftZone((0.0,), 0.3)


def test_an_outline_needs_non_negative_sizes() -> None:
    with pytest.raises(InputError, match="link_margin_m must be a finite distance >= 0 m"):
        RobotOutline(link_margin_m=-0.01)


@pytest.mark.parametrize("q", [np.zeros(7), np.full(12, math.nan), np.zeros(13)])
def test_clearance_refuses_a_configuration_it_cannot_read(q: np.ndarray) -> None:
    with pytest.raises(InputError, match="a robot configuration is"):
        clearance(q, LiftZone((1.0, 0.0), 0.3), OUTLINE)
