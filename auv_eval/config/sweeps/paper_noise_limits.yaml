# Stability against sensor noise (paper section VI, Fig. 16: single MRAFC runs at k = 0.7, "partial
# instability", and k = 1.0, "unstable"), for all three controllers, with statistics over 32 seeds.
#   auv-experiment sweep --definition paper_noise_limits --out DIR
# Our sensor-noise model (the controller sees eta + n_k); the authors' variant: paper_noise_authors_limits.
scenario: paper_noise
description: "Sensor noise k = 0.05 .. 1.0 (Table III: 0.15; the paper's limit runs: 0.7 and 1.0), 32 seeds, paper profile."
profile: paper
controllers: [lqr, mrac, mrafc]
seeds: 32
noise_levels: [0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
lost_position_rms: 1.0
