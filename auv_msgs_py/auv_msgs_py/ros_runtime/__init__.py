"""Shared rclpy runtime of the suite's nodes: process entry (``--help``, clean config errors, signals,
shutdown order), a lean WaitSet executor, QoS lookup, lockstep start-up gates and raw CDR fast paths.

Only this subpackage and the node modules import rclpy (docs/dev/helper_preamble.md). Importing the
subpackage itself imports nothing from ROS: each module imports rclpy where it needs it, so a node's
``--help`` answers without starting ROS.

Modules: node_main (process entry and exit codes), lean_executor (one persistent wait set, direct
callbacks), qos_profiles (rclpy profiles of the topic table, keep-all in lockstep), lockstep_gate
(publisher/subscription match requirements with a timeout), cdr_codecs (pre-built raw messages
for the per-step topics), angle_continuity (undo the quaternion's angle wrap), scenario_params
(``scenario_file`` parameter and sections of the resolved scenario), scenario_timing (step times of
the ``simulation`` section for packages that cannot import auv_sim).
"""
