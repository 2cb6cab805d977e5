"""Waypoint-spiral and set-point reference generation for the auv-mrafc suite."""
