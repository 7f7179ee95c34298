import numpy as np
import pytest

from baxter_imitate.tasks import success
from baxter_imitate.tasks.success import PlaceFlags, PourFlags

TARGET_XY = np.array([0.7, -0.1])
RIM_Z = 0.85
UPRIGHT = np.array([0.0, 0.0, 1.0])


def _tilted(deg):
    a = np.deg2rad(deg)
    return np.array([np.sin(a), 0.0, np.cos(a)])


def _mouth(offset_cm, z=RIM_Z + 0.03, direction=(0.6, 0.8)):
    d = np.asarray(direction) / np.linalg.norm(direction)
    return np.array([*(TARGET_XY + d * offset_cm / 100), z])


@pytest.mark.parametrize("direction", [(1, 0), (0, 1), (0.6, -0.8)])
def test_pour_reach_edge_at_5_cm(direction):
    near = success.update_pour(
        PourFlags(), _mouth(4.9, direction=direction), UPRIGHT, TARGET_XY, RIM_Z
    )
    far = success.update_pour(
        PourFlags(), _mouth(5.1, direction=direction), UPRIGHT, TARGET_XY, RIM_Z
    )
    assert near.reached and not far.reached
    assert not near.poured  # upright: no pour


def test_pour_needs_the_mouth_above_the_rim():
    below = success.update_pour(
        PourFlags(), _mouth(1.0, z=RIM_Z - 0.001), UPRIGHT, TARGET_XY, RIM_Z
    )
    assert not below.reached


def test_pour_needs_tilt_past_90_degrees_within_5_cm():
    assert success.update_pour(PourFlags(), _mouth(4.9), _tilted(91), TARGET_XY, RIM_Z).poured
    assert not success.update_pour(PourFlags(), _mouth(4.9), _tilted(89), TARGET_XY, RIM_Z).poured
    # tilted past 90 degrees but 5.1 cm away: neither reached nor poured
    flags = success.update_pour(PourFlags(), _mouth(5.1), _tilted(120), TARGET_XY, RIM_Z)
    assert not flags.poured and not flags.is_success


def test_pour_flags_latch():
    flags = success.update_pour(PourFlags(), _mouth(1.0), _tilted(120), TARGET_XY, RIM_Z)
    assert flags.reached and flags.poured and flags.is_success
    later = success.update_pour(flags, _mouth(30.0), UPRIGHT, TARGET_XY, RIM_Z)
    assert later == flags


BOX_XY = np.array([0.75, 0.2])
BOX_RIM = 0.83


def _obj(offset_cm, z):
    return np.array([BOX_XY[0] + offset_cm / 100, BOX_XY[1], z])


def test_place_reach_edge_at_5_cm():
    assert success.update_place(
        PlaceFlags(), _obj(4.9, 0.9), 0.3, False, False, BOX_XY, BOX_RIM
    ).reached
    assert not success.update_place(
        PlaceFlags(), _obj(5.1, 0.9), 0.3, False, False, BOX_XY, BOX_RIM
    ).reached
    assert not success.update_place(
        PlaceFlags(), _obj(1.0, 0.82), 0.3, False, True, BOX_XY, BOX_RIM
    ).reached


def test_place_drop_edge_at_5_cm_and_at_rest():
    def drop(offset_cm, speed=0.0, released=True, inside=True):
        return success.update_place(
            PlaceFlags(), _obj(offset_cm, 0.78), speed, released, inside, BOX_XY, BOX_RIM
        )

    assert drop(4.9).dropped and drop(4.9).is_success
    assert not drop(5.1).dropped
    assert not drop(1.0, speed=0.05).dropped  # still moving
    assert not drop(1.0, released=False).dropped  # still in the gripper
    assert not drop(1.0, inside=False).dropped  # e.g. on the rim


def test_pour_measures_the_closest_approach_and_where_the_cup_first_tilted():
    flags = PourFlags()
    assert flags.measures() == {"closest_m": None, "tilt_offset_m": None}  # nothing yet
    path = [  # (offset cm, above the rim, tilt deg)
        (20.0, True, 0), (0.5, False, 0), (6.0, True, 0), (5.5, True, 95), (3.0, True, 120),
        (8.0, True, 10),
    ]  # fmt: skip
    for offset, above, tilt in path:
        z = RIM_Z + 0.03 if above else RIM_Z - 0.01
        flags = success.update_pour(flags, _mouth(offset, z=z), _tilted(tilt), TARGET_XY, RIM_Z)
    measures = flags.measures()
    # 0.5 cm was below the rim: not an approach; 3 cm was, tilted, so it poured too
    assert measures["closest_m"] == pytest.approx(0.03)
    assert measures["tilt_offset_m"] == pytest.approx(0.055)  # the first tilted step's, kept
    assert flags.reached and flags.poured
    # reached is exactly "closest_m within 5 cm"
    for offset in (4.9, 5.1):
        one = success.update_pour(PourFlags(), _mouth(offset), UPRIGHT, TARGET_XY, RIM_Z)
        assert one.reached == (one.measures()["closest_m"] <= success.REACH_RADIUS)


def test_place_measures_the_closest_approach_and_where_it_was_let_go():
    def step(flags, offset_cm, z, released):
        return success.update_place(flags, _obj(offset_cm, z), 0.3, released, False, BOX_XY,
                                    BOX_RIM)  # fmt: skip

    loose = step(PlaceFlags(), 2.0, 0.9, released=True)  # never held: no release to measure
    assert loose.measures() == {"closest_m": pytest.approx(0.02), "release_offset_m": None}
    flags = PlaceFlags()
    for offset, z, released in [(30, 0.80, False), (7, 0.9, False), (4, 0.9, False),
                                (6, 0.9, True), (1, 0.82, True), (9, 0.9, False)]:  # fmt: skip
        flags = step(flags, offset, z, released)
    measures = flags.measures()
    assert measures["closest_m"] == pytest.approx(0.04)  # 1 cm was below the rim
    assert measures["release_offset_m"] == pytest.approx(0.06)  # the first let-go, kept
    assert flags.reached and flags.held


def test_tilt_and_distance_helpers():
    assert success.tilt_angle(UPRIGHT) == 0.0
    assert np.rad2deg(success.tilt_angle(_tilted(120))) == pytest.approx(120)
    assert success.horizontal_distance([0, 0, 5], [0.03, 0.04, -1]) == pytest.approx(0.05)


def test_bead_fraction():
    positions = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], float)
    speeds = np.array([0.0, 0.0, 0.5, 0.0])
    inside = lambda p: p[0] < 2.5  # noqa: E731
    assert success.bead_fraction_inside(positions, speeds, inside) == 0.5
    assert success.bead_fraction_inside(np.zeros((0, 3)), np.zeros(0), inside) == 0.0
