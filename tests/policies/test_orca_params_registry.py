"""OrcaParams validation and loading, and the policy registry."""

from pathlib import Path

import pytest

from corca_env.config import ConfigError, configs_dir, load_yaml
from corca_env.policies.base import Policy
from corca_env.policies.goal_seek import GoalSeekPolicy
from corca_env.policies.orca import OrcaParams, OrcaPolicy
from corca_env.policies.random_policy import RandomPolicy
from corca_env.policies.registry import POLICY_NAMES, make_policy

YAML = configs_dir() / "policies" / "orca.yaml"


def test_shipped_yaml_spells_out_exactly_the_defaults() -> None:
    assert OrcaParams.from_yaml(YAML) == OrcaParams()
    assert set(load_yaml(YAML)) == set(OrcaParams.__dataclass_fields__)


def test_unknown_key_is_rejected_with_a_hint(tmp_path: Path) -> None:
    path = tmp_path / "orca.yaml"
    path.write_text("time_horizonn: 3.0\n")
    with pytest.raises(ConfigError, match=r"orca\.time_horizonn.*did you mean 'time_horizon'"):
        OrcaParams.from_yaml(path)


@pytest.mark.parametrize(
    ("field", "value", "allowed"),
    [
        ("neighbor_dist", 0.0, "> 0"),
        ("max_neighbors", -1, ">= 0"),
        ("time_horizon_obst", -2.0, "> 0"),
        ("radius", 0.0, "null or a value > 0"),
        ("safety_margin_m", -0.1, ">= 0"),
        ("perturbation_mps", -1e-3, ">= 0"),
        ("diff_extra_radius_m", -0.01, "null or a value >= 0"),
    ],
)
def test_invalid_values_name_field_value_and_rule(field: str, value: float, allowed: str) -> None:
    with pytest.raises(ConfigError, match=rf"orca\.{field}={value!r} .*{allowed}"):
        OrcaParams.from_dict({field: value})


def test_wrong_type_is_rejected() -> None:
    with pytest.raises(ConfigError, match=r"orca\.max_neighbors"):
        OrcaParams.from_dict({"max_neighbors": 2.5})


def test_registry_builds_every_named_policy() -> None:
    assert {"orca", "goal_seek", "random", "sb3:PATH"} <= set(POLICY_NAMES)
    kinds = {"orca": OrcaPolicy, "goal_seek": GoalSeekPolicy, "random": RandomPolicy}
    for name in POLICY_NAMES:
        if name.endswith(":PATH"):
            continue  # prefixed names need their argument (tested with their policy)
        policy = make_policy(name)
        assert isinstance(policy, Policy)
        if name in kinds:
            assert isinstance(policy, kinds[name])


def test_registry_passes_parameters() -> None:
    policy = make_policy("orca", time_horizon=5.0)
    assert isinstance(policy, OrcaPolicy) and policy.params.time_horizon == 5.0
    with pytest.raises(ConfigError, match=r"orca\.time_horizon"):
        make_policy("orca", time_horizon=-1.0)


def test_unknown_policy_lists_names_with_a_hint() -> None:
    with pytest.raises(ValueError, match=r"'orac'; did you mean 'orca'\?.*goal_seek"):
        make_policy("orac")
