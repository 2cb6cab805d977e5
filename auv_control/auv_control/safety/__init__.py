"""Safety decisions of the controller node, free of ROS (issue 6: drop-in for a real vehicle stack).

Modules, each with one job:
  input_validation  is one odometry / reference message usable (frames, finite, ranges, unit
                    quaternion, stamp not in the future)?
  watchdog          are the newest inputs present, valid and fresh (stamp age in the node clock)?
  arming            lifecycle-active / armed / emergency-stop state machine (std_srvs semantics)
  supervisor        the policy combining both: publish nothing, command zero thrust, or run the law
                    (and when the law must restart from the measured state)
  output_guard      the final guard on every published command value (finite, within the limits)
  command_stats     loop rate and saturation fraction over a window (for /diagnostics)
  diagnostics_report  level, message and key values of the node's DiagnosticStatus

The node (auv_control.nodes.controller_node) only moves messages in and out of these objects.
"""
