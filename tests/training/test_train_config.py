import pytest

from corca_env.config import ConfigError
from corca_env.training.config import load_train_config
from corca_env.training.vec_env import CorcaVecEnv

PPO_YAML = "configs/train/ppo.yaml"


def test_copy_params_apply_to_their_copy_only() -> None:
    config = load_train_config(
        PPO_YAML,
        "corridor_headon",
        {"n_envs": 3, "mix": ["crossing"], "copy_params": [{}, {}, {"num_robots": 2}]},
    )
    specs = config.env_specs()
    assert [s.scenario for s in specs] == ["corridor_headon", "crossing", "corridor_headon"]
    assert [dict(s.scenario_params) for s in specs] == [{}, {}, {"num_robots": 2}]
    venv = CorcaVecEnv(specs)
    try:
        assert venv.num_envs == 8 + 8 + 2
    finally:
        venv.close()


def test_copy_params_are_checked_per_copy() -> None:
    with pytest.raises(ConfigError, match=r"copy 1 \(crossing, copy_params\).*num_robots"):
        load_train_config(
            PPO_YAML,
            "corridor_headon",
            {"n_envs": 2, "mix": ["crossing"], "copy_params": [{}, {"num_robots": 3}]},
        )
    with pytest.raises(ConfigError, match=r"copy_params.*at most n_envs=1"):
        load_train_config(PPO_YAML, "crossing", {"copy_params": [{}, {}]})
