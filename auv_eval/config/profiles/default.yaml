# Profile "default": our engineering choices for the same scenarios (not a reproduction).
# Merged onto a scenario by `auv-experiment run|resolve --profile default` (scenario < profile < CLI).
#   - classical RK4, dt = 0.005 s, controller every step, tf = 125 s;
#   - MRAFC with our verified LMI gains (auv_control lmi_synthesis: vehicle-parallel design with a
#     decay rate, certificate checked with numpy before use; the paper's LMI set is infeasible);
#   - every controller tracks the guidance's heading (on the spiral: the tangent of the sampled
#     spline path) and gets the guidance's body-velocity feed-forward nu_ref.
profile: default
description: RK4, verified LMI gains for the MRAFC, guidance path-tangent heading and velocity feed-forward.
overlay:
  simulation:
    integrator: rk4
    dt: 0.005
    control_period: 0.005
    duration: 125.0
  controller:
    lqr:
      reference: {heading: guidance, velocity: feedforward}
    mrac:
      reference: {heading: guidance, velocity: feedforward}
    mrafc:
      gains: lmi
      reference: {heading: guidance, velocity: feedforward}
by_trajectory_kind:
  spiral:
    trajectory: {heading: spline_tangent}
