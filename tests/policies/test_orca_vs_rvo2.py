"""Differential test: our ORCA against RVO2 itself (pyrvo) on random scenes.

RVO2 computes in float32, so even on identical (float32-rounded) inputs the answers differ by
rounding. Where the least-violation program (LP3) is ill-conditioned (nearly antiparallel
lines make its minimizer nearly non-unique) that rounding can move RVO2's answer far along the
optimal set; there both answers must still reach the same LP3 objective.
"""

import numpy as np
import pyrvo  # noqa: F401  (a test dependency: a missing pyrvo must fail, not skip)

from corca_env.testing.rvo2 import (
    agent_categories,
    our_new_velocities,
    random_scene,
    rvo2_new_velocities,
)

SCENES = 1200


def test_matches_rvo2_on_random_scenes() -> None:
    rng = np.random.default_rng(20110901)
    errors, overlap, lp3, gaps = [], [], [], []
    for k in range(SCENES):
        scene = random_scene(rng, with_obstacle=k % 2 == 1)
        ours, theirs = our_new_velocities(scene), rvo2_new_velocities(scene)
        errors.append(np.linalg.norm(ours - theirs, axis=1))
        flags, gap = agent_categories(scene, ours, theirs)
        overlap.append(flags["overlap"])
        lp3.append(flags["lp3"])
        gaps.append(gap)
    err, gap = np.concatenate(errors), np.concatenate(gaps)
    overlap, lp3 = np.concatenate(overlap), np.concatenate(lp3)
    # The scenes cover every case.
    assert err.size > 5000
    assert 0.1 < overlap.mean() < 0.9 and 0.1 < lp3.mean() < 0.9
    assert (~overlap & lp3).sum() > 100
    # Without overlap, the velocities agree; only ill-conditioned LP3 cases may differ, and
    # there our answer is at least as good for LP3's objective, and such cases are rare.
    clean = ~overlap
    far = clean & (err > 1e-4)
    assert not (far & ~lp3).any(), err[far & ~lp3]
    assert (gap[far] <= 1e-4).all(), gap[far]
    assert far.sum() <= 0.001 * clean.sum()
    # Overall: almost everyone agrees within 1e-3 m/s.
    assert (err <= 1e-3).mean() >= 0.997
