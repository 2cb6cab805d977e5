"""Waypoint-spiral and set-point reference generation for the auv-mrafc suite (pure, no rclpy).

MODEL.md section 3: the authors' waypoint generator, the paper's spiral and regulation schedule.
"""
from .heading import authors_heading, tangent_heading
from .reference import Reference
from .setpoints import paper_initial_state, regulation_setpoints
from .spiral import AUTHORS_SPIRAL_SPEED, paper_spiral, spiral_waypoints
from .waypoint_trajectory import waypoint_trajectory

__all__ = [
    "AUTHORS_SPIRAL_SPEED",
    "Reference",
    "authors_heading",
    "paper_initial_state",
    "paper_spiral",
    "regulation_setpoints",
    "spiral_waypoints",
    "tangent_heading",
    "waypoint_trajectory",
]
