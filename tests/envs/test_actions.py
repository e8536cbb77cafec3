"""Direct tests of the strict action validation (corca_env.envs.actions)."""

import numpy as np
import pytest

from corca_env.envs.actions import validate_action, validate_action_array, validate_action_dict

LIVE = ["robot_0", "robot_1", "robot_2"]


def test_good_dict_gives_float64_rows_in_live_order() -> None:
    actions = {
        "robot_2": (1, -1),
        "robot_0": np.array([0.5, 0.25], dtype=np.float32),
        "robot_1": [np.int64(0), np.float64(0.75)],
    }
    out = validate_action_dict(actions, LIVE)
    assert out.dtype == np.float64 and out.shape == (3, 2)
    np.testing.assert_array_equal(out, [[0.5, 0.25], [0.0, 0.75], [1.0, -1.0]])


@pytest.mark.parametrize(
    "bad",
    [
        ["0.5", "0.5"],
        [b"1", 0.0],
        [True, 0.0],
        np.array([True, False]),
        np.array(["0.5", "0.5"]),
        b"ab",
        "ab",
        [1j, 0.0],
        np.array([1j, 0.0]),
        [0.5],
        [0.5, 0.5, 0.5],
        [[0.5, 0.5]],
        0.5,
        None,
        {"v": 0.5, "w": 0.5},
        [np.nan, 0.0],
        [0.0, np.inf],
        np.array([0.0, -np.inf]),
        [None, 0.0],
        np.array([0.5, 0.5], dtype=object),
    ],
)
def test_bad_action_names_the_agent_and_the_rule(bad: object) -> None:
    actions = {"robot_0": [0.0, 0.0], "robot_1": bad, "robot_2": [0.0, 0.0]}
    with pytest.raises(ValueError, match=r"action of robot_1=.*expected a pair \(shape \(2,\)\)"):
        validate_action_dict(actions, LIVE)
    with pytest.raises(ValueError, match="robot_1"):
        validate_action("robot_1", bad)


def test_unknown_missing_and_non_dict() -> None:
    with pytest.raises(ValueError, match="'robot_9', which is not live"):
        validate_action_dict({**{a: [0, 0] for a in LIVE}, "robot_9": [0, 0]}, LIVE)
    with pytest.raises(ValueError, match=r"no action for live agents \['robot_2'\]"):
        validate_action_dict({"robot_0": [0, 0], "robot_1": [0, 0]}, LIVE)
    with pytest.raises(ValueError, match="expected a dict"):
        validate_action_dict([[0, 0]] * 3, LIVE)


def test_array_form() -> None:
    out = validate_action_array(np.zeros((3, 2), dtype=np.float32), LIVE)
    assert out.dtype == np.float64
    np.testing.assert_array_equal(validate_action_array([[1, 0], (0, 1), [0.5, 0.5]], LIVE)[2], 0.5)
    with pytest.raises(ValueError, match=r"shape \(2, 2\): expected \(3, 2\)"):
        validate_action_array(np.zeros((2, 2)), LIVE)
    bad = np.zeros((3, 2))
    bad[1, 0] = np.nan
    with pytest.raises(ValueError, match=r"action of robot_1=.*not finite"):
        validate_action_array(bad, LIVE)
    with pytest.raises(ValueError, match=r"action of robot_2=.*holds '1'"):
        validate_action_array([[0, 0], [0, 0], ["1", 0]], LIVE)
    with pytest.raises(ValueError, match="robot_0"):
        validate_action_array(np.array([[True, False]] * 3), LIVE)
    with pytest.raises(ValueError, match="expected an"):
        validate_action_array("abc", LIVE)
