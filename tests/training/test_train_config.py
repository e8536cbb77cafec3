import itertools

import pytest

from corca_env.config import ConfigError
from corca_env.training.config import load_train_config, parse_set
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


def test_exponent_floats_read_as_numbers_in_set_and_in_files(tmp_path) -> None:
    config = load_train_config(PPO_YAML, "crossing", parse_set(["ppo.learning_rate=1e-4"]))
    assert config.ppo.learning_rate == 1e-4
    blocks = tmp_path / "ppo.yaml"
    blocks.write_text("default:\n  ppo: {learning_rate: 3E-5}\n", encoding="utf-8")
    assert load_train_config(blocks, "crossing").ppo.learning_rate == 3e-5
    assert parse_set(["eval.scenarios=[e5]"]) == {"eval": {"scenarios": ["e5"]}}


def test_a_block_may_name_its_own_scenario(tmp_path) -> None:
    from corca_env.training.train import _resolve, build_parser

    blocks = tmp_path / "ppo.yaml"
    blocks.write_text(
        "default:\n  total_timesteps: 7\ncrossing_stage2:\n  scenario: crossing\n  n_envs: 2\n",
        encoding="utf-8",
    )
    args = build_parser().parse_args(["--config", str(blocks), "--scenario", "crossing_stage2"])
    config, run = _resolve(args)
    assert (config.scenario, config.n_envs, config.total_timesteps) == ("crossing", 2, 7)
    assert run.name == "crossing_stage2_seed0"
    assert load_train_config(blocks, "crossing").n_envs == 1  # no block: the default only


def test_each_baseline_stage_starts_from_the_default_run_folder_of_the_one_before() -> None:
    from corca_env.config import load_yaml

    blocks = load_yaml(PPO_YAML)
    chain = ["random_arena", "baseline_stage1", "baseline_stage2"]
    for before, stage in itertools.pairwise(chain):
        assert blocks[stage]["init_from"] == f"runs/train/{before}_seed0/model.zip"
        assert blocks[stage]["scenario"] == "random_arena"
    with pytest.raises(ConfigError, match=r"init_from=.*run the stage that writes it first"):
        load_train_config(PPO_YAML, "baseline_stage1", {"init_from": "runs/train/none/model.zip"})
