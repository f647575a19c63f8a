"""Scenario: parse, validate and default the scenario file (CONTRACT.md, "Scenario file").

Every problem raises :class:`ScenarioError` whose message names the field (a dotted path such as
``obstacles[2].size``) and what is wrong with it, in one line.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

SCENARIO_VERSION = 1

HEIGHT_RANGE_M = (1.4, 2.1)
MASS_RANGE_KG = (40.0, 120.0)
SPEED_RANGE_MPS = (0.6, 1.6)
SEXES = ("male", "female")
PUSH_BODIES = (
    "torso",
    "head",
    "upper_arm_l",
    "upper_arm_r",
    "forearm_l",
    "forearm_r",
    "thigh_l",
    "thigh_r",
    "shank_l",
    "shank_r",
    "foot_l",
    "foot_r",
)
WORLD_LIMIT_M = 10_000.0  # coordinates beyond this are refused as absurd
MAX_OBSTACLE_SIZE_M = 1_000.0
MAX_TIME_S = 3_600.0


class ScenarioError(ValueError):
    """An invalid scenario. ``str(err)`` is one line naming the field and the problem."""

    def __init__(self, field_path: str, problem: str) -> None:
        self.field_path = field_path
        self.problem = problem
        super().__init__(f"{field_path}: {problem}" if field_path else problem)

    def __reduce__(self):
        # picklable with its two arguments: raised in a worker process (a batch of walks run with
        # multiprocessing), it reaches the parent as itself instead of hanging the pool
        return (type(self), (self.field_path, self.problem))


@dataclass(frozen=True)
class WalkerParams:
    """The character and its walk. Style fields scale the human-normal gait (1.0 = normal)."""

    height_m: float = 1.75
    mass_kg: float = 70.0
    sex: str = "male"
    speed_mps: float = 1.3
    step_length_scale: float = 1.0  # stride relative to the human normal for this speed and leg length
    step_height_m: float = 0.08  # swing foot clearance
    arm_swing_scale: float = 1.0  # 0 = arms still, 1 = normal (~30 deg arc)
    torso_lean_deg: float = 2.0  # forward lean of the trunk while walking


@dataclass(frozen=True)
class Start:
    position: tuple[float, float] = (0.0, 0.0)
    heading_deg: float = 0.0


@dataclass(frozen=True)
class Goal:
    position: tuple[float, float]
    tolerance_m: float = 0.5


@dataclass(frozen=True)
class BoxObstacle:
    center: tuple[float, float]
    size: tuple[float, float, float]
    yaw_deg: float = 0.0
    shape: str = "box"


@dataclass(frozen=True)
class CylinderObstacle:
    center: tuple[float, float]
    radius: float
    height: float = 1.0
    shape: str = "cylinder"


@dataclass(frozen=True)
class PolygonObstacle:
    """A prism standing on the ground with a general (convex or concave) footprint, counter-clockwise or not."""

    points: tuple[tuple[float, float], ...]
    height: float = 1.0
    shape: str = "polygon"


Obstacle = BoxObstacle | CylinderObstacle | PolygonObstacle


@dataclass(frozen=True)
class Push:
    time_s: float
    body: str
    force_n: tuple[float, float, float]
    duration_s: float = 0.2
    torque_nm: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Scenario:
    version: int = SCENARIO_VERSION
    walker: WalkerParams = field(default_factory=WalkerParams)
    start: Start = field(default_factory=Start)
    goal: Goal | None = None
    waypoints: tuple[tuple[float, float], ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    pushes: tuple[Push, ...] = ()
    max_time_s: float = 60.0
    fps: int = 30
    seed: int = 0

    def to_dict(self) -> dict[str, Any]:
        """The normalized scenario (every default filled in) as plain JSON-able data."""
        d = _plain(self)
        d["waypoints"] = [list(w) for w in self.waypoints]
        return json.loads(json.dumps(d))


def _plain(v: Any) -> Any:
    """``dataclasses.asdict`` for the scenario's frozen dataclasses of numbers, strings and tuples, without
    its deep copies (a scenario of thousands of obstacles converts in milliseconds)."""
    if hasattr(v, "__dataclass_fields__"):
        return {k: _plain(getattr(v, k)) for k in v.__dataclass_fields__}
    if isinstance(v, (tuple, list)):
        return type(v)(_plain(x) for x in v)
    return v


# ----------------------------------------------------------------------------------------------------------
# Parsing helpers


def _number(
    v: Any, path: str, lo: float | None = None, hi: float | None = None, *, open_lo: bool = False
) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ScenarioError(path, f"expected a number, got {type(v).__name__} {json.dumps(v)[:40]}")
    x = float(v)
    if not math.isfinite(x):
        raise ScenarioError(path, f"must be finite, got {v}")
    if lo is not None and (x < lo or (open_lo and x == lo)):
        raise ScenarioError(path, f"must be {'>' if open_lo else '>='} {lo:g}, got {x:g}")
    if hi is not None and x > hi:
        raise ScenarioError(path, f"must be <= {hi:g}, got {x:g}")
    return x


def _int(v: Any, path: str, lo: int, hi: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        else:
            raise ScenarioError(path, f"expected an integer, got {json.dumps(v)[:40]}")
    if not lo <= v <= hi:
        raise ScenarioError(path, f"must be between {lo} and {hi}, got {v}")
    return v


def _vec(v: Any, n: int, path: str, lo: float | None = None, hi: float | None = None, open_lo=False):
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise ScenarioError(path, f"expected a list of {n} numbers, got {json.dumps(v)[:60]}")
    return tuple(_number(x, f"{path}[{i}]", lo, hi, open_lo=open_lo) for i, x in enumerate(v))


def _xy(v: Any, path: str) -> tuple[float, float]:
    return _vec(v, 2, path, -WORLD_LIMIT_M, WORLD_LIMIT_M)  # type: ignore[return-value]


def _obj(v: Any, path: str, allowed: set[str], required: set[str] = frozenset()) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise ScenarioError(path, f"expected an object, got {type(v).__name__}")
    for k in v:
        if k not in allowed:
            where = f"{path}.{k}" if path else k
            raise ScenarioError(where, f"unknown field (allowed: {', '.join(sorted(allowed))})")
    for k in required:
        if k not in v:
            raise ScenarioError(f"{path}.{k}" if path else k, "is required")
    return v


def _parse_walker(v: Any) -> WalkerParams:
    d = WalkerParams()
    o = _obj(v, "walker", set(asdict(d)))
    kw: dict[str, Any] = {}
    if "height_m" in o:
        kw["height_m"] = _number(o["height_m"], "walker.height_m", *HEIGHT_RANGE_M)
    if "mass_kg" in o:
        kw["mass_kg"] = _number(o["mass_kg"], "walker.mass_kg", *MASS_RANGE_KG)
    if "sex" in o:
        if o["sex"] not in SEXES:
            raise ScenarioError(
                "walker.sex", f"must be one of {', '.join(SEXES)}, got {json.dumps(o['sex'])[:30]}"
            )
        kw["sex"] = o["sex"]
    if "speed_mps" in o:
        kw["speed_mps"] = _number(o["speed_mps"], "walker.speed_mps", *SPEED_RANGE_MPS)
    if "step_length_scale" in o:
        kw["step_length_scale"] = _number(o["step_length_scale"], "walker.step_length_scale", 0.7, 1.3)
    if "step_height_m" in o:
        kw["step_height_m"] = _number(o["step_height_m"], "walker.step_height_m", 0.03, 0.2)
    if "arm_swing_scale" in o:
        kw["arm_swing_scale"] = _number(o["arm_swing_scale"], "walker.arm_swing_scale", 0.0, 2.0)
    if "torso_lean_deg" in o:
        kw["torso_lean_deg"] = _number(o["torso_lean_deg"], "walker.torso_lean_deg", -5.0, 15.0)
    return WalkerParams(**kw)


def _parse_obstacle(v: Any, path: str) -> Obstacle:
    if not isinstance(v, dict):
        raise ScenarioError(path, f"expected an object, got {type(v).__name__}")
    shape = v.get("shape")
    big = MAX_OBSTACLE_SIZE_M
    if shape == "box":
        o = _obj(v, path, {"shape", "center", "size", "yaw_deg"}, {"center", "size"})
        return BoxObstacle(
            center=_xy(o["center"], f"{path}.center"),
            size=_vec(o["size"], 3, f"{path}.size", 0.0, big, open_lo=True),  # type: ignore[arg-type]
            yaw_deg=_number(o.get("yaw_deg", 0.0), f"{path}.yaw_deg", -3600.0, 3600.0),
        )
    if shape == "cylinder":
        o = _obj(v, path, {"shape", "center", "radius", "height"}, {"center", "radius"})
        return CylinderObstacle(
            center=_xy(o["center"], f"{path}.center"),
            radius=_number(o["radius"], f"{path}.radius", 0.0, big, open_lo=True),
            height=_number(o.get("height", 1.0), f"{path}.height", 0.0, big, open_lo=True),
        )
    if shape == "polygon":
        o = _obj(v, path, {"shape", "points", "height"}, {"points"})
        pts = o["points"]
        if not isinstance(pts, list) or len(pts) < 3:
            raise ScenarioError(f"{path}.points", "expected a list of at least 3 [x, y] points")
        points = tuple(_xy(p, f"{path}.points[{i}]") for i, p in enumerate(pts))
        area2 = sum(
            points[i][0] * points[(i + 1) % len(points)][1] - points[(i + 1) % len(points)][0] * points[i][1]
            for i in range(len(points))
        )
        if abs(area2) < 1e-8:
            raise ScenarioError(f"{path}.points", "the footprint has no area")
        return PolygonObstacle(
            points=points, height=_number(o.get("height", 1.0), f"{path}.height", 0.0, big, open_lo=True)
        )
    raise ScenarioError(
        f"{path}.shape", f"must be one of box, cylinder, polygon, got {json.dumps(shape)[:30]}"
    )


def _parse_push(v: Any, path: str) -> Push:
    o = _obj(v, path, {"time_s", "body", "force_n", "torque_nm", "duration_s"}, {"time_s", "body"})
    body = o["body"]
    if body not in PUSH_BODIES:
        raise ScenarioError(
            f"{path}.body", f"unknown body {json.dumps(body)[:30]} (known: {', '.join(PUSH_BODIES)})"
        )
    force = _vec(o.get("force_n", [0.0, 0.0, 0.0]), 3, f"{path}.force_n", -5000.0, 5000.0)
    torque = _vec(o.get("torque_nm", [0.0, 0.0, 0.0]), 3, f"{path}.torque_nm", -1000.0, 1000.0)
    return Push(
        time_s=_number(o["time_s"], f"{path}.time_s", 0.0, MAX_TIME_S),
        body=body,
        force_n=force,  # type: ignore[arg-type]
        torque_nm=torque,  # type: ignore[arg-type]
        duration_s=_number(o.get("duration_s", 0.2), f"{path}.duration_s", 0.0, 60.0, open_lo=True),
    )


def parse_scenario(data: Any) -> Scenario:
    """Validate a decoded JSON document and fill in every default."""
    top = {
        "version",
        "walker",
        "start",
        "goal",
        "waypoints",
        "obstacles",
        "pushes",
        "max_time_s",
        "fps",
        "seed",
    }
    o = _obj(data, "", top, {"version"})
    version = o["version"]
    if isinstance(version, bool) or not isinstance(version, int):
        raise ScenarioError("version", f"expected an integer, got {json.dumps(version)[:30]}")
    if version != SCENARIO_VERSION:
        raise ScenarioError("version", f"this build reads version {SCENARIO_VERSION}, got {version}")
    kw: dict[str, Any] = {"version": version}
    if "walker" in o:
        kw["walker"] = _parse_walker(o["walker"])
    if "start" in o:
        s = _obj(o["start"], "start", {"position", "heading_deg"})
        kw["start"] = Start(
            position=_xy(s.get("position", [0.0, 0.0]), "start.position"),
            heading_deg=_number(s.get("heading_deg", 0.0), "start.heading_deg", -3600.0, 3600.0),
        )
    if o.get("goal") is not None:
        g = _obj(o["goal"], "goal", {"position", "tolerance_m"}, {"position"})
        kw["goal"] = Goal(
            position=_xy(g["position"], "goal.position"),
            tolerance_m=_number(g.get("tolerance_m", 0.5), "goal.tolerance_m", 0.05, 100.0),
        )
    if "waypoints" in o:
        wps = o["waypoints"]
        if not isinstance(wps, list):
            raise ScenarioError("waypoints", "expected a list of [x, y] points")
        kw["waypoints"] = tuple(_xy(w, f"waypoints[{i}]") for i, w in enumerate(wps))
    if "obstacles" in o:
        obs = o["obstacles"]
        if not isinstance(obs, list):
            raise ScenarioError("obstacles", "expected a list of obstacle objects")
        if len(obs) > 20_000:
            raise ScenarioError("obstacles", f"at most 20000 obstacles, got {len(obs)}")
        kw["obstacles"] = tuple(_parse_obstacle(ob, f"obstacles[{i}]") for i, ob in enumerate(obs))
    if "pushes" in o:
        ps = o["pushes"]
        if not isinstance(ps, list):
            raise ScenarioError("pushes", "expected a list of push objects")
        kw["pushes"] = tuple(_parse_push(p, f"pushes[{i}]") for i, p in enumerate(ps))
    if "max_time_s" in o:
        kw["max_time_s"] = _number(o["max_time_s"], "max_time_s", 0.0, MAX_TIME_S, open_lo=True)
    if "fps" in o:
        kw["fps"] = _int(o["fps"], "fps", 1, 240)
    if "seed" in o:
        kw["seed"] = _int(o["seed"], "seed", 0, 2**31 - 1)
    if kw.get("waypoints") and "goal" not in kw:
        raise ScenarioError("waypoints", "waypoints need a goal")
    return Scenario(**kw)


def _reject_constant(name: str) -> float:
    raise ScenarioError("", f"not valid JSON: {name} is not a number JSON allows")


def loads_scenario(text: str) -> Scenario:
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as e:
        raise ScenarioError("", f"not valid JSON: {e.msg} at line {e.lineno} column {e.colno}") from None
    return parse_scenario(data)


def load_scenario(path: str | Path) -> Scenario:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError("", f"scenario file not found: {p}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError("", f"cannot read scenario file {p}: {e}") from None
    return loads_scenario(text)


def scenario_from_dict(d: dict[str, Any]) -> Scenario:
    """Inverse of :meth:`Scenario.to_dict` (also accepts any valid scenario document)."""
    d = dict(d)
    if d.get("goal") is None:
        d.pop("goal", None)
    obs = []
    for ob in d.get("obstacles", []):
        ob = dict(ob)
        if ob.get("shape") == "box":
            ob = {k: ob[k] for k in ("shape", "center", "size", "yaw_deg") if k in ob}
        obs.append(ob)
    if "obstacles" in d:
        d["obstacles"] = obs
    return parse_scenario(d)
