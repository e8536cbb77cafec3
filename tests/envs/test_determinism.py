from typing import Any

import numpy as np

import corca_env


def _rollout(seed: int, steps: int = 500) -> list[tuple[Any, ...]]:
    env = corca_env.parallel_env(
        "antipodal_jittered",
        sonar={"noise_std_m": 0.02, "dropout_prob": 0.05},
        perception={"position_noise_std_m": 0.01},
        observation={"neighbors": 2},
        finish_mode="roam",
    )
    observations, _ = env.reset(seed=seed)
    action_rng = np.random.default_rng(1234)
    trace: list[tuple[Any, ...]] = [tuple(observations[a].tobytes() for a in env.agents)]
    for _ in range(steps):
        actions = {a: action_rng.uniform(-1, 1, 2) for a in env.agents}
        observations, rewards, terms, truncs, infos = env.step(actions)
        trace.append(
            (
                tuple(observations[a].tobytes() for a in sorted(observations)),
                tuple(rewards[a] for a in sorted(rewards)),
                tuple(repr(infos[a]) for a in sorted(infos)),
                tuple(terms.values()),
                tuple(truncs.values()),
            )
        )
        if not env.agents:
            break
    return trace


def test_same_seed_same_trajectory_bit_for_bit() -> None:
    first, second = _rollout(7), _rollout(7)
    assert len(first) == 501
    assert first == second


def test_different_seeds_differ() -> None:
    assert _rollout(7, steps=20) != _rollout(8, steps=20)


def test_reset_without_seed_continues_the_stream() -> None:
    env = corca_env.parallel_env("random_arena")
    first, _ = env.reset(seed=5)
    second, _ = env.reset()
    assert not np.array_equal(first["robot_0"], second["robot_0"])
    again, _ = env.reset(seed=5)
    np.testing.assert_array_equal(first["robot_0"], again["robot_0"])


def test_roaming_never_gives_two_robots_the_same_goal() -> None:
    env = corca_env.parallel_env("roaming", duration_s=120.0)
    env.reset(seed=2)
    rng = np.random.default_rng(0)
    reached = 0
    while env.agents:
        batch = env.observation_batch()
        # steer every robot straight at its goal so that arrivals happen often
        to_goal = batch.goals_world - batch.positions_world
        heading = np.arctan2(to_goal[:, 1], to_goal[:, 0]) - batch.headings_rad
        turn = np.clip(np.angle(np.exp(1j * heading)) / 0.5, -1, 1)
        actions = np.column_stack((np.cos(heading).clip(0, 1), turn)) + rng.normal(0, 0.01, (8, 2))
        _, _, _, _, infos = env.step(dict(zip(batch.agents, actions, strict=True)))
        goals = env.observation_batch().goals_world if env.agents else batch.goals_world
        assert len(np.unique(goals.round(9), axis=0)) == len(goals)
        reached = max(reached, sum(info["goals_reached"] for info in infos.values()))
    assert reached >= 8


def test_removed_robots_leave_the_world() -> None:
    env = corca_env.parallel_env("crossing", finish_mode="remove", duration_s=60.0)
    env.reset(seed=0)
    from corca_env.policies.team import make_team

    team = make_team("orca", slowdown_dist_m=0.0)
    team.reset(dict.fromkeys(env.agents))
    gone: set[str] = set()
    while env.agents:
        batch = env.observation_batch()
        env.step(dict(zip(batch.agents, team.act_batch(batch), strict=True)))
        gone |= set(env.possible_agents) - set(env.agents)
        if gone and env.agents:
            removed = [env.possible_agents.index(a) for a in gone]
            seen = env.observation_batch()
            for k, agent in enumerate(seen.agents):
                rel = seen.neighbors[k, : seen.neighbor_counts[k], :2] + seen.positions_world[k]
                for r in removed:
                    assert not np.any(np.all(np.isclose(rel, env.frame().poses[r, :2]), axis=1)), (
                        agent
                    )
    assert gone == set(env.possible_agents)


def test_step_array_is_step_as_arrays() -> None:
    envs = [corca_env.parallel_env("antipodal_jittered", finish_mode="remove") for _ in range(2)]
    for env in envs:
        env.reset(seed=3)
    rng = np.random.default_rng(0)
    while envs[0].agents:
        actions = rng.uniform(-1, 1, (len(envs[0].agents), 2))
        live = list(envs[0].agents)
        observations, rewards, terms, truncs, infos = envs[0].step(
            dict(zip(live, actions, strict=True))
        )
        step = envs[1].step_array(actions)
        assert envs[1].agents == envs[0].agents
        np.testing.assert_array_equal(
            step.record.positions_world, envs[0].last_record.positions_world
        )
        rows = [int(a.split("_")[1]) for a in live]
        assert step.acted.sum() == len(live) and step.acted[rows].all()
        np.testing.assert_array_equal(step.observations[rows], [observations[a] for a in live])
        assert step.rewards[rows].tolist() == [rewards[a] for a in live]
        assert step.terminated[rows].tolist() == [terms[a] for a in live]
        assert step.truncated[rows].tolist() == [truncs[a] for a in live]
        assert step.halted[rows].tolist() == [infos[a]["halted"] for a in live]
    assert envs[0].episode_summary() == envs[1].episode_summary()


def _passing_terms(weight: float) -> list[tuple[float, float]]:
    env = corca_env.parallel_env(
        "antipodal",
        scenario_params={"num_robots": 2, "radius_m": 2.0, "jitter_m": 0.3},
        reward={"passing": weight},
    )
    env.reset(seed=3)
    terms = []
    for _ in range(40):
        _, _, _, _, infos = env.step({a: np.array([1.0, 0.0]) for a in env.agents})
        terms.append(tuple(infos[a]["reward_terms"]["passing"] for a in ("robot_0", "robot_1")))
    return terms


def test_passing_term_is_off_by_default_and_mirrored_for_two_robots_head_on() -> None:
    assert not any(any(step) for step in _passing_terms(0.0))
    terms = np.array(_passing_terms(2.0))
    assert (terms != 0).any()
    assert (np.sign(terms[:, 0]) == np.sign(terms[:, 1])).all()  # both see the same side


def test_clearance_term_is_off_by_default_and_counts_a_robot_driving_into_a_wall() -> None:
    def clearance_terms(weight: float) -> np.ndarray:
        env = corca_env.parallel_env("crossing", reward={"clearance": weight})
        env.reset(seed=0)
        terms = []
        for _ in range(150):  # full speed ahead: the robots reach the walls or each other
            _, _, _, _, infos = env.step({a: np.array([1.0, 0.0]) for a in env.agents})
            terms.append([infos[a]["reward_terms"]["clearance"] for a in env.agents])
        return np.array(terms)

    assert not clearance_terms(0.0).any()
    terms = clearance_terms(-1.0)
    assert (terms < 0).any() and (terms >= -1.0).all()


def test_touching_term_is_off_by_default_and_charges_every_step_of_a_contact() -> None:
    def touching_terms(weight: float) -> np.ndarray:
        env = corca_env.parallel_env(
            "antipodal",
            scenario_params={"num_robots": 2, "radius_m": 1.5},
            reward={"touching": weight},
        )
        env.reset(seed=0)
        terms = []
        for _ in range(80):  # both drive straight at each other and keep pushing
            _, _, _, _, infos = env.step({a: np.array([1.0, 0.0]) for a in env.agents})
            terms.append([infos[a]["reward_terms"]["touching"] for a in env.agents])
        return np.array(terms)

    assert not touching_terms(0.0).any()
    terms = touching_terms(-1.0)
    assert set(np.unique(terms)) == {-1.0, 0.0}
    assert (terms[:, 0] == terms[:, 1]).all()  # a contact touches both robots
    assert (terms[-10:] == -1.0).all()  # still pressed together: charged step after step
