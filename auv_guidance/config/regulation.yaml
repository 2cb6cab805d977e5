# The paper's regulation scenario (MODEL.md section 3), read by auv_guidance.guidance_config.
# Set points are [x, y, z] in metres (NED) and [phi, theta, psi] in DEGREES (converted on load).
regulation:
  dt: 0.005
  tf: 125.0
  eta1: {position: [2.0, -2.0, 1.0], attitude_deg: [0.0, 0.0, 180.0]}   # t <= tf/3
  eta2: {position: [1.2, -1.2, 2.0], attitude_deg: [0.0, 0.0, 180.0]}   # tf/3 < t <= 2 tf/3
  eta3: {position: [0.6, 0.8, 3.0], attitude_deg: [0.0, 0.0, 110.0]}    # t > 2 tf/3
