# The noise sweep with the authors' noise variant (MODEL.md section 4: the noisy pose enters the
# plant's J(eta), g(eta) and the heading rule, the feedback uses the true state), the model their
# Table III and limit runs (Fig. 16) used.
#   auv-experiment sweep --definition paper_noise_authors_limits --out DIR
scenario: paper_noise_authors
description: "Authors' noise variant k = 0.05 .. 1.0, 32 seeds, paper profile."
profile: paper
controllers: [lqr, mrac, mrafc]
seeds: 32
noise_levels: [0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
lost_position_rms: 1.0
