"""Random scenarios (benchmarks.random_scenarios): every field drawn over its range, walked and checked."""

import numpy as np
import pytest

from benchmarks.random_scenarios import check_scenario, random_scenario, result_problems
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import Simulation


def test_the_draws_are_valid_and_repeatable():
    docs = [random_scenario(i, 10.0) for i in range(200)]
    for d in docs:
        parse_scenario(d)  # raises if a draw is not a valid scenario
    assert docs[7] == random_scenario(7, 10.0)
    assert any(d.get("waypoints") for d in docs) and any(d.get("pushes") for d in docs)
    assert any(d.get("obstacles") for d in docs) and any("goal" not in d for d in docs)


@pytest.mark.parametrize("i", [0, 3, 9, 12])
def test_random_scenarios_walk_without_warnings_and_replay_bit_for_bit(i):
    """Scenarios with obstacles, pushes, waypoints, style settings and frame rates drawn at random: no exception,
    no MuJoCo warning, consistent arrays, a bit-for-bit replay and a file that loads back the same."""
    row = check_scenario(random_scenario(i, 6.0))
    assert row["status"] in ("reached", "timeout", "fell", "unreachable"), row
    assert row["problems"] == [], row["problems"]


def test_a_result_that_does_not_replay_is_reported():
    sim = Simulation(parse_scenario(random_scenario(11, 3.0)))
    res = sim.run()
    assert result_problems(sim, res) == []
    res.ctrl = np.roll(res.ctrl, 1, axis=0)  # the controls one step late: the recording cannot be replayed
    assert any(p.startswith("replay differs") for p in result_problems(sim, res))
