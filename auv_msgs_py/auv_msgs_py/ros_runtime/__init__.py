"""The suite's rclpy runtime: what every node process of auv_sim, auv_guidance and auv_control shares
(README.md beside this file is the map). It lives in auv_msgs_py, the lowest package every node
depends on, next to the message contract it serves; the pure cores never import it.

Only this subpackage and the node modules import rclpy (docs/dev/helper_preamble.md). Importing the
subpackage itself imports nothing from ROS: each module imports rclpy where it needs it, so a node's
``--help`` answers without starting ROS.

Modules. Process: node_main (entry, signals, shutdown order, exit codes), node_container
(``suite_container``: several nodes in one process), ros_arguments (params
files, rcl's argument errors and undeclared parameters as one-line errors), suite_node (the nodes'
shared construction and exit protocol, the /clock-driven sample publisher), executors (choice of
executor: rclpy's SingleThreadedExecutor or lean_executor, a wait-set loop on rclpy internals that
the lockstep suite uses for speed), participant (outputs to flush, exit codes, gate and upstream
watch), scenario_params (common parameters, ``scenario_file`` and its sections), realtime_scheduling
(SCHED_FIFO, paced GC). Lockstep: lockstep_gate (publisher/subscription match requirements with a
timeout), lead_pacing, sim_clock (use_sim_time without a /clock reader per node), scenario_timing
(step times of ``simulation`` for packages that cannot import auv_sim). Wire: qos_profiles (rclpy
profiles of the topic table, keep-all in lockstep), cdr_codecs (pre-built raw messages for the
per-step topics), angle_continuity (undo the quaternion's angle wrap), wire_conventions (NED/FRD
state <-> Odometry and wrench numbers in NED/FRD or ENU/FLU), wire_state (the Odometry round trip as
pure functions, for in-process runs that must match DDS bit for bit).

Lockstep protocol of the nodes (details in auv_sim/nodes/simulator_node.py): every node creates its
outputs, waits until they have their readers, then subscribes to its inputs; the simulator, whose
gate opens last, publishes x_k and /clock t_k, the reference and disturbance nodes answer each
/clock step (one step ahead by default: lead_steps), the noise injector each true sample, the controller each (measured, reference) pair
of equal stamp with exactly one message per output topic; the simulator integrates step k once it
holds the disturbance of step k and, on controller steps, the (k + 1)-th command message. Every
node exits 0 by itself after step N.
"""
