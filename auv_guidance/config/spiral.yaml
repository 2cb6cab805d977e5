# The paper's spiral reference (MODEL.md section 3), read by auv_guidance.guidance_config.
spiral:
  dt: 0.005            # s, sample period (authors: Euler step)
  tf: 125.0            # s, duration; 25 001 samples
  segments: 8          # waypoint segments (16 for the finer variant)
  radius: 2.5          # m
  center: [2.5, 0.0]   # m, NED (x, y) of the circle centre
  depth: 10.0          # m, final depth (z down)
  speed: null          # m/s of chord length s; null = chord / segment time (0.12246 for 8 segments)
  heading: authors     # authors: atan2(cx - x, y - cy); spline_tangent: atan2(y'(s), x'(s))
  grid_step: 0.001     # m, fine grid of s
  advance_first: false # false: look up the grid point, then advance s_check (the authors' order)
