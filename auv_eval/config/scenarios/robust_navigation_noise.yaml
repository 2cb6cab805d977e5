# robust_navigation_noise (issue 12, beyond the paper): the paper spiral measured by a plausible
# navigation suite instead of the paper's noise model. The paper adds ONE draw to all six pose
# components (a common mode the estimator separates easily, docs/robustness.md); here every state
# component has its own independent Gaussian error, velocities included, as an acoustic position fix,
# an AHRS, a DVL and a gyro would give: position 0.1 m, roll / pitch 0.005 rad, heading 0.02 rad,
# DVL 0.01 m/s, gyro 0.002 rad/s (1 sigma, per 5 ms sample, seeded by simulation.seed).
name: robust_navigation_noise
description: "Paper spiral with independent per-axis navigation noise (position 0.1 m, heading 0.02 rad, DVL 0.01 m/s)."
vehicle: {file: paper_auv}          # auv_sim/config/paper_auv.yaml (MODEL.md sections 1-2)
simulation:
  # integrator, dt and control_period come from the profile (paper: Euler; default: RK4; both
  # dt = control_period = 0.005 s)
  duration: 125.0                   # s, 25 001 samples (the paper's runs)
  # eta0 = [2.5, -2.5, 0, 0, 0, 180 deg], nu0 = 0 for every controller (MODEL.md section 3)
  initial_state: [2.5, -2.5, 0.0, 0.0, 0.0, 3.141592653589793, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  seed: 0
  time_mode: lockstep
trajectory:                         # the paper's descending spiral (MODEL.md section 3)
  kind: spiral
  tf: 125.0                         # s, time scale of the one-turn spiral (independent of duration)
  segments: 8
  radius: 2.5                       # m
  center: [2.5, 0.0]                # m, NED
  depth: 10.0                       # m
  # speed and heading come from the profile (paper: 0.122 m/s, authors; default: null = chord /
  # segment time 0.12246 m/s, spline_tangent)
  grid_step: 0.001                  # m
  advance_first: false
controller:
  name: mrafc                       # --controller lqr|mrac|mrafc|all overrides
disturbance: []                     # none
noise:                              # independent Gaussian per component (auv_sim.sensor_noise.GaussianNoiseConfig)
  kind: gaussian
  mode: sensor
  position_std: 0.1                 # m, x y z
  attitude_std: [0.005, 0.005, 0.02]  # rad, phi theta psi
  linear_velocity_std: 0.01         # m/s, u v w (DVL)
  angular_velocity_std: 0.002       # rad/s, p q r (gyro)
