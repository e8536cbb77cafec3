"""Rendering one episode of a policy to an MP4 (or GIF) file, atomically."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from corca_env.atomic import publish
from corca_env.envs.factory import parallel_env
from corca_env.policies.team import make_team, policy_seeds


def render_episode(
    path: str | Path,
    scenario: str,
    policy: str,
    seed: int = 0,
    duration_s: float | None = None,
    policy_params: Mapping[str, Any] | None = None,
    env: Mapping[str, Any] | None = None,
    scenario_params: Mapping[str, Any] | None = None,
) -> int:
    """Run one episode with ``rgb_array`` rendering and write it as a video; return the frames.

    The container follows the suffix (``.mp4`` through imageio-ffmpeg, ``.gif`` through Pillow).
    """
    import imageio.v2 as imageio

    overrides = dict(env or {})
    if duration_s is not None:
        overrides["duration_s"] = duration_s
    sim = parallel_env(
        scenario, render_mode="rgb_array", scenario_params=scenario_params, **overrides
    )
    sim.reset(seed=seed)
    team = make_team(policy, **(policy_params or {}))
    team.reset(dict(zip(sim.agents, policy_seeds(seed, len(sim.agents)), strict=True)))
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temp = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.stem}.", suffix=target.suffix
    )
    os.close(handle)
    fps = sim.metadata["render_fps"]
    options: dict[str, Any] = {"fps": fps}
    if target.suffix == ".mp4":
        options |= {"codec": "libx264", "macro_block_size": 1, "quality": 7}
    frames = 0
    try:
        with imageio.get_writer(temp, **options) as writer:
            # Some imageio releases type the writer without append_data.
            writer.append_data(_frame(sim))  # type: ignore[attr-defined, unused-ignore]
            while sim.agents:
                batch = sim.observation_batch()
                sim.step(dict(zip(batch.agents, team.act_batch(batch), strict=True)))
                writer.append_data(_frame(sim))  # type: ignore[attr-defined, unused-ignore]
                frames += 1
        publish(temp, target)
    except BaseException:
        Path(temp).unlink(missing_ok=True)
        raise
    finally:
        sim.close()
    return frames + 1


def _frame(sim: Any) -> Any:
    """The current ``rgb_array`` frame; no frame is an error, not a blank video."""
    image = sim.render()
    if image is None:
        raise RuntimeError("render_mode 'rgb_array' returned no frame")
    return image
