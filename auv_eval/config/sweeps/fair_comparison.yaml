# Fair comparison of the three laws (issue 12 item 4): every law on every scenario over the same 32
# seeds, default profile (the tracking laws; the estimator wherever the profile turns it on).
#   auv-experiment sweep --definition fair_comparison --out DIR                     # DIR/<scenario>/sweep.*
#   auv-experiment sweep --definition fair_comparison --adaptation off --controller mrafc --out DIR
# scripts/make_robustness_report.py runs it with adaptation on and off and writes docs/robustness.md.
# Scenarios without active noise (or another seeded input) are seed-independent: one run stands for
# all seeds (n = 1 in the outputs).
scenarios:
  - paper_ideal
  - paper_noise            # sensor noise k = 0.15 (Table III)
  - paper_noise_0p7        # the paper's noise limit runs (Fig. 16)
  - paper_noise_1p0
  - robust_navigation_noise  # independent Gaussian errors per state (position fix, AHRS, DVL, gyro)
  - paper_disturbance      # wave pulse 0.4 (Table II)
  - paper_disturbance_1p2  # the paper's "unstable" pulse (Fig. 11)
  # The plant != design model scenarios (issue 12 item 3, the `plant:` section; seed-independent)
  - robust_mismatch        # mass and inertia +25 %, damping x1.5, 1 N heavy
  - robust_current         # 0.1 m/s current across the spiral
  - robust_thruster_loss   # one thruster at 50 % from t = 40 s
profile: default
controllers: [lqr, mrac, mrafc]
seeds: 32
lost_position_rms: 1.0
