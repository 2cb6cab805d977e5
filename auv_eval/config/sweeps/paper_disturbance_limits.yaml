# Stability against the wave pulse (paper section VI, Fig. 11: single MRAFC runs at amplitude 1.0,
# "leaves the path and recovers", and 1.2, "unstable"), for all three controllers.
#   auv-experiment sweep --definition paper_disturbance_limits --out DIR
# No noise: every run is seed-independent, so one run per amplitude and controller is made.
scenario: paper_disturbance
description: "Wave-pulse amplitude 0.2 .. 1.6 (Table II: 0.4; the paper's limit runs: 1.0 and 1.2), paper profile."
profile: paper
controllers: [lqr, mrac, mrafc]
seeds: 1
disturbance_amplitudes: [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6]
lost_position_rms: 1.0
