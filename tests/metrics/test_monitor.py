"""Deadlock monitor on hand-made trajectories with known halts, clusters and deadlocks."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from corca_env.config import MonitorConfig
from corca_env.metrics import DeadlockMonitor, MonitorFlags
from corca_env.metrics.monitor import component_labels

N_HALT = 10  # t_halt 1 s at dt 0.1 s
N_DEADLOCK = 100  # t_deadlock 10 s


def run(monitor: DeadlockMonitor, script: Any, steps: int, **step_kw: Any) -> list[MonitorFlags]:
    return [monitor.update(script.step(**step_kw)) for _ in range(steps)]


def counts(monitor: DeadlockMonitor) -> tuple[int, int, int, int, int]:
    return (
        monitor.halts_single,
        monitor.halts_multiple_separate,
        monitor.halts_multiple_overlapping,
        monitor.deadlocks,
        monitor.collisions,
    )


def test_single_robot_stopping_alone_is_one_single_halt(make_script, config) -> None:
    s = make_script([[0.0, 0.0]], [[10.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    moving = run(m, s, 5, vel=[[0.5, 0.0]])
    assert not any(f.halted.any() for f in moving)
    stopped = run(m, s, 200, vel=[[0.0, 0.0]])
    assert [f.halted[0] for f in stopped[: N_HALT + 1]] == [False] * (N_HALT - 1) + [True, True]
    assert counts(m) == (1, 0, 0, 0, 0)
    assert not any(f.in_overlap.any() or f.in_deadlock.any() for f in stopped)


def test_slow_creep_counts_as_halted_but_cruising_does_not(make_script, config) -> None:
    s = make_script([[0.0, 0.0]], [[10.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    assert not run(m, s, 30, vel=[[0.06, 0.0]])[-1].halted[0]
    assert run(m, s, 30, vel=[[0.04, 0.0]])[-1].halted[0]


def test_turning_in_place_is_manoeuvring_not_halting(make_script, config) -> None:
    s = make_script([[0.0, 0.0]], [[10.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    flags = run(m, s, 30, turn=[-0.5])  # 3 s on the spot, turning away from the goal
    assert not any(f.halted.any() for f in flags)
    assert counts(m) == (0, 0, 0, 0, 0)
    assert run(m, s, N_HALT, turn=[0.1])[-1].halted[0]  # below w_halt_radps: halted


def test_robot_waiting_at_goal_is_not_halted(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [5.0, 0.0]], [[0.0, 0.0], [9.0, 0.0]])
    s.at_goal[0] = True
    m = DeadlockMonitor(config, s.setup)
    flags = run(m, s, 50, vel=[[0.0, 0.0], [0.5, 0.0]])
    assert not any(f.halted.any() for f in flags)
    assert counts(m) == (0, 0, 0, 0, 0)


def test_inactive_robot_is_not_halted(make_script, config) -> None:
    s = make_script([[0.0, 0.0]], [[5.0, 0.0]])
    s.active[0] = False
    m = DeadlockMonitor(config, s.setup)
    assert not run(m, s, 50)[-1].halted.any()


def test_two_robots_stopped_far_apart_are_multiple_separate(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [6.0, 0.0]], [[0.0, 9.0], [6.0, 9.0]])
    m = DeadlockMonitor(config, s.setup)
    run(m, s, 5, vel=[[0.0, 0.0], [0.0, 0.5]])
    run(m, s, 50, vel=[[0.0, 0.0], [0.0, 0.0]])
    assert counts(m) == (1, 1, 0, 0, 0)  # the first halted alone, the second while it was halted


def test_simultaneous_separate_halts_count_per_robot(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [6.0, 0.0]], [[0.0, 9.0], [6.0, 9.0]])
    m = DeadlockMonitor(config, s.setup)
    flags = run(m, s, 50)
    assert counts(m) == (0, 2, 0, 0, 0)
    assert flags[-1].halted.all() and not flags[-1].in_overlap.any()


def test_halt_far_from_a_cluster_is_multiple_separate(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [1.0, 0.0], [6.0, 0.0]], [[5.0, 0.0], [-4.0, 0.0], [6.0, 9.0]])
    m = DeadlockMonitor(config, s.setup)
    run(m, s, 20, vel=[[0, 0], [0, 0], [0, 0.5]])
    run(m, s, 20, vel=[[0, 0], [0, 0], [0, 0]])
    assert counts(m)[:3] == (0, 1, 1)


def test_moving_robot_touching_a_cluster_member_counts_one_collision(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [1.0, 0.0], [0.0, 5.0]], [[5.0, 0.0], [-4.0, 0.0], [0.0, 9.0]])
    m = DeadlockMonitor(config, s.setup)
    run(m, s, 20, vel=[[0, 0], [0, 0], [0, 0.5]])
    s.touching[2] = True  # the mover touches something: not a halted cluster's contact
    run(m, s, 5)
    assert m.collisions == 0
    s.touching[0] = True
    run(m, s, 5)
    assert m.collisions == 1


def test_face_to_face_is_one_overlap_then_one_deadlock_after_t_deadlock(make_script, config):
    s = make_script([[0.0, 0.0], [1.0, 0.0]], [[5.0, 0.0], [-4.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    flags = run(m, s, N_HALT + N_DEADLOCK + 300)
    formed = N_HALT - 1  # index of the step at which both became halted
    assert not flags[formed - 1].in_overlap.any() and flags[formed].in_overlap.all()
    assert not flags[formed + N_DEADLOCK - 1].in_deadlock.any()
    assert flags[formed + N_DEADLOCK].in_deadlock.all()
    assert counts(m) == (0, 0, 1, 1, 0)
    deadlocked_steps = sum(int(f.in_deadlock.sum()) for f in flags)
    assert deadlocked_steps == 2 * (len(flags) - formed - N_DEADLOCK)


def test_deadlock_is_not_declared_before_t_deadlock(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [1.0, 0.0]], [[5.0, 0.0], [-4.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    run(m, s, N_HALT - 1 + N_DEADLOCK)
    assert m.deadlocks == 0
    run(m, s, 1)
    assert m.deadlocks == 1


def test_touching_halted_robots_are_a_collision_counted_once(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [0.8, 0.0]], [[5.0, 0.0], [-4.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    run(m, s, 20)
    s.touching[:] = True
    run(m, s, 30)
    s.touching[:] = False
    run(m, s, 5)
    s.touching[:] = True
    run(m, s, 5)
    assert counts(m)[2:] == (1, 0, 1)


def test_touching_halted_robots_are_a_collision_and_never_a_deadlock(make_script, config):
    s = make_script([[0.0, 0.0], [0.8, 0.0]], [[5.0, 0.0], [-4.0, 0.0]])
    s.touching[:] = True
    m = DeadlockMonitor(config, s.setup)
    flags = run(m, s, N_HALT + 3 * N_DEADLOCK)  # pinned together far beyond t_deadlock
    assert counts(m) == (0, 0, 1, 0, 1)
    assert all(f.in_overlap.all() for f in flags[N_HALT:])
    assert not any(f.in_deadlock.any() for f in flags)


def test_contact_only_after_the_deadlock_leaves_it_a_deadlock(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [0.8, 0.0]], [[5.0, 0.0], [-4.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    run(m, s, N_HALT + N_DEADLOCK)
    s.touching[:] = True
    flags = run(m, s, 20)
    assert counts(m) == (0, 0, 1, 1, 0)  # classified once, when the deadline passed untouched
    assert all(f.in_deadlock.all() for f in flags)


def test_touching_while_moving_is_not_a_halt_collision(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [0.8, 0.0]], [[5.0, 0.0], [-4.0, 0.0]])
    s.touching[:] = True
    m = DeadlockMonitor(config, s.setup)
    run(m, s, 20, vel=[[0.0, 0.3], [0.0, 0.3]])
    assert m.collisions == 0


def test_progress_breaks_a_deadlock_candidate(make_script, config) -> None:
    # Robot 0 creeps towards its goal just under v_halt: 0.2 m every 5 s restarts the clock.
    s = make_script([[0.0, 0.0], [0.9, 0.0]], [[-5.0, 0.0], [-4.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    flags = run(m, s, 140, vel=[[-0.045, 0.0], [0.0, 0.0]])
    assert all(f.in_overlap.all() for f in flags[N_HALT:])
    assert m.deadlocks == 0 and not any(f.in_deadlock.any() for f in flags)
    assert m.halts_multiple_overlapping == 1
    run(m, s, N_DEADLOCK + 1, vel=[[0.0, 0.0], [0.0, 0.0]])  # stops creeping: deadlock
    assert m.deadlocks == 1


def test_moving_away_from_the_goal_is_not_progress(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [0.9, 0.0]], [[5.0, 0.0], [-4.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    run(m, s, N_HALT - 1 + N_DEADLOCK + 1, vel=[[0.0, 0.045], [0.0, 0.0]])
    assert m.deadlocks == 1


def test_goal_change_restarts_the_clock(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [1.0, 0.0]], [[5.0, 0.0], [-4.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    run(m, s, N_HALT - 1 + N_DEADLOCK - 10)
    s.goals[0] = [0.0, 5.0]
    run(m, s, 20)
    assert m.deadlocks == 0


def test_cluster_formation_counted_once_over_many_steps_and_joins(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [1.0, 0.0], [2.0, -5.0]], [[5.0, 0.0], [-4.0, 0.0], [2.0, 5.0]])
    m = DeadlockMonitor(config, s.setup)
    run(m, s, 150, vel=[[0, 0], [0, 0], [0, 0.2]])
    assert counts(m) == (0, 0, 1, 1, 0)
    s.pos[2] = [2.0, 0.0]
    flags = run(m, s, 50, vel=[[0, 0], [0, 0], [0, 0]])  # robot 2 halts next to robot 1: joins
    assert counts(m) == (0, 0, 1, 1, 0)
    assert flags[-1].in_overlap.all() and flags[-1].in_deadlock.all()


def test_merge_keeps_counts_and_split_does_not_add(make_script, config) -> None:
    # Two pairs form separately; a fifth robot halts between them and bridges them into one.
    s = make_script(
        [[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [4.0, 0.0], [2.0, 3.0]],
        [[9.0, 0.0], [-9.0, 0.0], [9.0, 0.0], [-9.0, 0.0], [2.0, -9.0]],
    )
    m = DeadlockMonitor(config, s.setup)
    run(m, s, 30, vel=[[0, 0]] * 4 + [[0, -0.5]])
    assert m.halts_multiple_overlapping == 2
    s.pos[4] = [2.0, 0.0]
    flags = run(m, s, 30, vel=[[0, 0]] * 5)
    assert flags[-1].in_overlap.all() and counts(m)[:3] == (0, 0, 2)
    flags = run(m, s, 30, vel=[[0, 0]] * 4 + [[0, 1.0]])  # the bridge leaves: split
    assert m.halts_multiple_overlapping == 2
    assert flags[-1].in_overlap.tolist() == [True, True, True, True, False]
    run(m, s, 30)
    assert m.deadlocks == 2  # each piece of the split goes on with the merged clock


def test_cluster_that_dissolves_and_reforms_counts_again(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [1.0, 0.0]], [[5.0, 0.0], [-4.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    run(m, s, 20)
    run(m, s, 10, vel=[[0, 0], [0.5, 0]])  # robot 1 drives off: robot 0 is left halted alone
    run(m, s, 10, vel=[[0, 0], [-0.5, 0]])  # ... and comes back
    run(m, s, 20, vel=[[0, 0], [0, 0]])
    assert counts(m)[:3] == (0, 0, 2)


def test_stuck_follows_navground_threshold(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [3.0, 0.0]], [[5.0, 0.0], [3.0, 0.0]])
    s.at_goal[1] = True
    m = DeadlockMonitor(config, s.setup)
    f = m.update(s.step(vel=[[0, 0], [0, 0]]))
    assert f.stuck.tolist() == [True, False] and not f.halted.any()  # stuck has no duration
    assert not m.update(s.step(vel=[[0.01, 0], [0, 0]])).stuck.any()


def test_thresholds_are_configurable(make_script) -> None:
    s = make_script([[0.0, 0.0]], [[10.0, 0.0]])
    m = DeadlockMonitor(MonitorConfig(v_halt_mps=0.1, t_halt_s=0.3), s.setup)
    assert [f.halted[0] for f in run(m, s, 4, vel=[[0.08, 0.0]])] == [False, False, True, True]


@pytest.mark.parametrize(
    ("edges", "expected"),
    [([], [0, 1, 2, 3]), ([(0, 3)], [0, 1, 2, 0]), ([(3, 2), (2, 1), (1, 0)], [0, 0, 0, 0])],
)
def test_component_labels(edges: list[tuple[int, int]], expected: list[int]) -> None:
    adj = np.eye(4, dtype=bool)
    for i, j in edges:
        adj[i, j] = adj[j, i] = True
    assert component_labels(adj).tolist() == expected


def test_a_robot_dithering_in_place_is_stalled_but_never_halted(make_script, config) -> None:
    s = make_script([[0.0, 0.0]], [[10.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    flags = [f for k in range(300) for f in run(m, s, 1, vel=[[0.3 if k % 2 else -0.3, 0.0]])]
    assert not any(f.halted[0] for f in flags)  # 0.3 m/s back and forth: never slow
    assert [f.stalled[0] for f in flags].index(True) == N_DEADLOCK  # the clock starts at step 1
    assert (m.stalls, m.stall_steps, m.deadlocks) == (1, 300 - N_DEADLOCK, 0)


def test_progress_or_a_new_goal_ends_a_stall_and_the_next_one_counts_again(
    make_script, config
) -> None:
    s = make_script([[0.0, 0.0]], [[10.0, 0.0]])
    m = DeadlockMonitor(config, s.setup)
    run(m, s, N_DEADLOCK + 5, vel=[[0.0, 0.0]])
    assert m.stalls == 1
    assert not run(m, s, 1, vel=[[2.5, 0.0]])[-1].stalled[0]  # 0.25 m closer in one step
    assert run(m, s, N_DEADLOCK, vel=[[0.0, 0.0]])[-1].stalled[0]
    s.goals[0] = [-10.0, 0.0]  # farther, but a new goal restarts the clock
    assert not run(m, s, 1)[-1].stalled[0]
    assert m.stalls == 2


def test_at_goal_or_inactive_robots_never_stall(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [5.0, 0.0]], [[0.0, 0.0], [9.0, 0.0]])
    s.at_goal[0], s.active[1] = True, False
    m = DeadlockMonitor(config, s.setup)
    assert not any(f.stalled.any() for f in run(m, s, 3 * N_DEADLOCK))
    assert m.stalls == 0
