# Stability limit of the tracking laws against independent per-axis navigation noise (beyond the
# paper's one-draw model): robust_navigation_noise with every standard deviation scaled by the level
# (1 = position 0.1 m, heading 0.02 rad, DVL 0.01 m/s, gyro 0.002 rad/s), 32 seeds per level, default
# profile (the estimator on, fusing pose and velocities).
#   auv-experiment sweep --definition navigation_noise_limits [--adaptation off] [--estimator off] --out DIR
scenario: robust_navigation_noise
description: "Independent navigation noise scaled 1 .. 16 (position 0.1 .. 1.6 m), 32 seeds, default profile."
profile: default
controllers: [lqr, mrac, mrafc]
seeds: 32
noise_levels: [1.0, 2.0, 4.0, 8.0, 16.0]
lost_position_rms: 1.0
