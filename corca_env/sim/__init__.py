"""The simulation core: episodes over index-based arrays, free of PettingZoo and Gymnasium."""

from corca_env.sim.episode import Episode, StepArrays
from corca_env.sim.frame import Frame
from corca_env.sim.infos import step_infos
from corca_env.sim.rewards import REWARD_TERMS

__all__ = ["REWARD_TERMS", "Episode", "Frame", "StepArrays", "step_infos"]
