"""Warm start (``init_from``): a curriculum stage starts from a saved model's weights."""

from pathlib import Path

import gymnasium
import pytest
import torch

from corca_env.config import ConfigError
from corca_env.training.config import load_train_config
from corca_env.training.policy import LAYOUT_ATTRIBUTE, layout, save_model
from corca_env.training.train import _model
from corca_env.training.vec_env import CorcaVecEnv

PPO_YAML = "configs/train/ppo.yaml"
SMALL = {
    "ppo": {"n_steps": 16, "batch_size": 64, "net_arch": [8]},
    "scenario_params": {"num_robots": 4},
}


def _saved_model(tmp_path: Path, seed: int, overrides: dict, with_layout: bool = True) -> Path:
    """A fresh, untrained model of the ``crossing`` block with ``overrides``, saved to a zip."""
    config = load_train_config(PPO_YAML, "crossing", {**SMALL, "seed": seed, **overrides})
    env = CorcaVecEnv(config.env_specs())
    try:
        path = tmp_path / f"seed{seed}_{with_layout}.zip"
        model = _model(config, env, tmp_path, None)
        if with_layout:
            setattr(model, LAYOUT_ATTRIBUTE, layout(config.env_config()))
        save_model(model, path)
    finally:
        env.close()
    return path


def _start(tmp_path: Path, overrides: dict) -> dict[str, torch.Tensor]:
    config = load_train_config(PPO_YAML, "crossing", {**SMALL, **overrides})
    env = CorcaVecEnv(config.env_specs())
    try:
        return _model(config, env, tmp_path, None).policy.state_dict()
    finally:
        env.close()


def test_a_warm_start_begins_with_the_source_weights(tmp_path: Path) -> None:
    source = _saved_model(
        tmp_path, seed=1, overrides={"ppo": {**SMALL["ppo"], "log_std_init": 0.3}}
    )
    warm = _start(tmp_path, {"seed": 2, "init_from": str(source)})
    cold = _start(tmp_path, {"seed": 1})  # same seed, not warm: differs only in log std
    assert torch.equal(warm["log_std"], torch.full_like(warm["log_std"], 0.3))
    assert all(torch.equal(warm[k], cold[k]) for k in warm if k != "log_std")
    other_seed = _start(tmp_path, {"seed": 2})
    assert not all(torch.equal(warm[k], other_seed[k]) for k in warm)


def test_a_source_of_another_shape_or_layout_is_refused(tmp_path: Path) -> None:
    source = _saved_model(tmp_path, seed=0, overrides={})
    with pytest.raises(ConfigError, match=r"init_from: .*net_arch"):
        _start(tmp_path, {"init_from": str(source), "ppo": {**SMALL["ppo"], "net_arch": [16]}})
    with pytest.raises(ConfigError, match=r"init_from: .*trained on layout .*'neighbors': 0"):
        _start(tmp_path, {"init_from": str(source), "observation": {"neighbors": 2}})
    plain = _saved_model(tmp_path, seed=0, overrides={}, with_layout=False)  # e.g. a foreign PPO
    with pytest.raises(ConfigError, match=r"observation_space of shape \(22,\).*\(32,\)"):
        _start(tmp_path, {"init_from": str(plain), "observation": {"neighbors": 2}})


def test_a_missing_source_is_named(tmp_path: Path) -> None:
    missing = str(tmp_path / "nope.zip")
    with pytest.raises(ConfigError, match=r"init_from.*nope\.zip.*an existing model\.zip"):
        load_train_config(PPO_YAML, "crossing", {"init_from": missing})


def _model_with_wider_bounds(tmp_path: Path, with_layout: bool) -> Path:
    """A saved model whose declared observation bounds differ from today's (same encoding)."""
    config = load_train_config(PPO_YAML, "crossing", {**SMALL, "seed": 1})
    env = CorcaVecEnv(config.env_specs())
    try:
        model = _model(config, env, tmp_path, None)
        if with_layout:
            setattr(model, LAYOUT_ATTRIBUTE, layout(config.env_config()))
        space = model.observation_space
        model.observation_space = gymnasium.spaces.Box(
            space.low - 1.0, space.high, dtype=space.dtype
        )
        path = tmp_path / f"wider_{with_layout}.zip"
        save_model(model, path)
    finally:
        env.close()
    return path


def test_declared_bounds_may_differ_only_where_the_saved_layout_matches(tmp_path: Path) -> None:
    warm = _start(tmp_path, {"seed": 2, "init_from": str(_model_with_wider_bounds(tmp_path, True))})
    cold = _start(tmp_path, {"seed": 1})
    assert all(torch.equal(warm[k], cold[k]) for k in warm)
    plain = _model_with_wider_bounds(tmp_path, with_layout=False)
    with pytest.raises(ConfigError, match=r"observation_space of other bounds"):
        _start(tmp_path, {"init_from": str(plain)})
