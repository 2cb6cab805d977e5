"""Shared rclpy runtime of the suite's nodes: process entry (``--help``, clean config errors, signals,
shutdown order), a lean WaitSet executor, QoS lookup, lockstep start-up gates and raw CDR fast paths.

Only this subpackage and the node modules import rclpy (docs/dev/helper_preamble.md). Importing the
subpackage itself imports nothing from ROS: each module imports rclpy where it needs it, so a node's
``--help`` answers without starting ROS.

Modules: node_main (process entry and exit codes), lean_executor (a wait-set executor calling
callbacks directly), participant (outputs to flush, exit codes, gate and upstream watch of a node),
lockstep_gate (publisher/subscription match requirements with a timeout), qos_profiles (rclpy
profiles of the topic table, keep-all in lockstep), cdr_codecs (pre-built raw messages for the
per-step topics), sim_clock (use_sim_time without a /clock reader per node), angle_continuity
(undo the quaternion's angle wrap), wire_conventions (NED/FRD state <-> Odometry and wrench numbers
in NED/FRD or ENU/FLU), wire_state (the Odometry round trip as pure functions, for
in-process runs that must match DDS bit for bit), scenario_params (common parameters, ``scenario_file`` and its
sections), scenario_timing (step times of ``simulation`` for packages that cannot import auv_sim).

Lockstep protocol of the nodes (details in auv_sim/nodes/simulator_node.py): every node creates its
outputs, waits until they have their readers, then subscribes to its inputs; the simulator, whose
gate opens last, publishes x_k and /clock t_k, the reference and disturbance nodes answer each
/clock step (one step ahead by default: lead_steps), the noise injector each true sample, the controller each (measured, reference) pair
of equal stamp with exactly one message per output topic; the simulator integrates step k once it
holds the disturbance of step k and, on controller steps, the (k + 1)-th command message. Every
node exits 0 by itself after step N.
"""
