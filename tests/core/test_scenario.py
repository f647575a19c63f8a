import json

import pytest

from benchmarks.start_bench import CONTRACT_EXAMPLE  # CONTRACT.md's example scenario
from walker_addon.core.scenario import (
    BoxObstacle,
    CylinderObstacle,
    ScenarioError,
    loads_scenario,
    parse_scenario,
    scenario_from_dict,
)


def test_contract_example_parses_and_round_trips():
    s = parse_scenario(CONTRACT_EXAMPLE)
    assert isinstance(s.obstacles[0], BoxObstacle) and s.obstacles[0].yaw_deg == 30.0
    assert isinstance(s.obstacles[1], CylinderObstacle)
    assert s.waypoints == ((3.0, 1.0),)
    assert s.pushes[0].force_n == (0.0, 350.0, 0.0)
    assert scenario_from_dict(json.loads(json.dumps(s.to_dict()))) == s


def test_only_version_is_required_and_defaults_are_documented_values():
    s = parse_scenario({"version": 1})
    assert s.goal is None and s.obstacles == () and s.pushes == ()
    assert s.start.position == (0.0, 0.0) and s.start.heading_deg == 0.0
    assert s.walker.height_m == 1.75 and s.max_time_s == 60.0 and s.fps == 30


@pytest.mark.parametrize(
    "doc, field",
    [
        ({}, "version"),
        ({"version": 2}, "version"),
        ({"version": "1"}, "version"),
        ({"version": 1, "colour": "red"}, "colour"),
        ({"version": 1, "walker": {"height_m": 2.5}}, "walker.height_m"),
        ({"version": 1, "walker": {"mass_kg": 30}}, "walker.mass_kg"),
        ({"version": 1, "walker": {"sex": "x"}}, "walker.sex"),
        ({"version": 1, "walker": {"speed_mps": 3.0}}, "walker.speed_mps"),
        ({"version": 1, "walker": {"height_m": True}}, "walker.height_m"),
        ({"version": 1, "goal": {"position": [1.0]}}, "goal.position"),
        (
            {"version": 1, "obstacles": [{"shape": "box", "center": [0, 0], "size": [1, -1, 1]}]},
            "obstacles[0].size[1]",
        ),
        ({"version": 1, "obstacles": [{"shape": "cone", "center": [0, 0]}]}, "obstacles[0].shape"),
        (
            {"version": 1, "obstacles": [{"shape": "cylinder", "center": [0, 0], "radius": 1e9}]},
            "obstacles[0].radius",
        ),
        ({"version": 1, "pushes": [{"time_s": 1, "body": "tail", "force_n": [0, 0, 0]}]}, "pushes[0].body"),
        ({"version": 1, "max_time_s": -1}, "max_time_s"),
        ({"version": 1, "fps": 0}, "fps"),
    ],
)
def test_invalid_fields_are_named(doc, field):
    with pytest.raises(ScenarioError) as e:
        parse_scenario(doc)
    assert e.value.field_path == field
    assert "\n" not in str(e.value)


@pytest.mark.parametrize(
    "text", ['{"version": 1, "max_time_s": NaN}', '{"version": 1, "fps": Infinity}', "{", "[]"]
)
def test_non_finite_and_malformed_json_refused(text):
    with pytest.raises(ScenarioError):
        loads_scenario(text)


def test_scenario_error_survives_a_worker_process():
    """A batch run with multiprocessing gets the worker's ScenarioError back as itself (before, unpickling it
    failed inside the pool's result thread and the batch hung)."""
    import pickle

    with pytest.raises(ScenarioError) as e:
        parse_scenario({"version": 1, "walker": {"speed_mps": 1.7}})
    back = pickle.loads(pickle.dumps(e.value))
    assert type(back) is ScenarioError and str(back) == str(e.value)
    assert (back.field_path, back.problem) == (e.value.field_path, e.value.problem)
