"""Navigation: global route planning on the inflated obstacle map plus the paper's reactive layer.

numpy only (never bpy or matplotlib). See docs/planner.md.
"""

from .geometry import (
    ObstacleMap,
    bearing_range,
    footprint,
    inflate_convex,
    inflated_parts,
    point_in_polygon,
    signed_distance,
    triangulate,
    walker_to_world,
    world_to_walker,
    wrap_angle,
)
from .global_plan import PlanResult, plan_route, smooth_polyline
from .reactive import NavCommand, Navigator, WalkerLimits, half_width_for_height, make_navigator

__all__ = [
    "NavCommand",
    "Navigator",
    "ObstacleMap",
    "PlanResult",
    "WalkerLimits",
    "bearing_range",
    "footprint",
    "half_width_for_height",
    "inflate_convex",
    "inflated_parts",
    "make_navigator",
    "plan_route",
    "point_in_polygon",
    "signed_distance",
    "smooth_polyline",
    "triangulate",
    "walker_to_world",
    "world_to_walker",
    "wrap_angle",
]
