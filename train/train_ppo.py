"""Train a shared-parameter PPO policy: a thin entry point to :func:`corca_env.training.main`.

Example: ``python train/train_ppo.py --scenario random_arena --out runs/train/ppo_baseline``.
"""

import sys

from corca_env.training import main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
