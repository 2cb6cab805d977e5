# The paper's published RMS tracking errors (Tables I-III; values as printed, MODEL.md section 6).
# Units: m for x, y, z and rad for phi, theta, psi; RMS over all 25 001 samples (tf = 125 s, dt = 5 ms)
# of eta - eta_ref (the authors did not wrap the angle errors). Used by `auv-evaluate --compare`.
axes: [x, y, z, phi, theta, psi]
duration: 125.0
notes:
  - "MRAC rows are the RMS of the authors' reference-model output error on a linear plant, not of the tracking error (MODEL.md 5.2): not comparable with a nonlinear-plant tracking RMS."
  - "LQR rows came from a slightly different Riccati solution; a faithful scipy ARE lands a few percent off, more where the loop diverges (MODEL.md section 6)."
tables:
  - id: I
    title: "Table I: RMS error of eta, ideal conditions"
    scenarios: [paper_ideal]
    rms:
      lqr:   [0.6112, 1.6412, 0.0115, 0.0104, 0.0025, 1.5238]
      mrac:  [0.2494e-3, 0.1624e-3, 0.2831e-3, 0.0062e-3, 0.0205e-3, 0.0745e-3]
      mrafc: [0.0654, 0.0625, 0.0793, 0.0012, 0.0118, 0.0396]
    notes: []
  - id: II
    title: "Table II: RMS error of eta, external disturbance (wave, amplitude 0.4)"
    scenarios: [paper_disturbance]
    rms:
      lqr:   [0.6822, 1.9137, 0.0115, 0.0906, 0.0024, 1.8175]
      mrac:  [5.4224, 2.6114, 0.0012, 1.2548, 0.0108, 3.7446]
      mrafc: [0.0654, 0.0636, 0.0793, 0.0866, 0.0117, 0.0403]
    notes:
      - "Published with amplitude 0.4 (0.8 does not reproduce it)."
      - "MRAFC theta 0.0117 is most likely a transcription error for 0.0177 (MODEL.md section 6)."
  - id: III
    title: "Table III: RMS error of eta, noise k = 0.15"
    scenarios: [paper_noise, paper_noise_authors]
    rms:
      lqr:   [2.4640, 1.8176, 0.0120, 0.0364, 0.0052, 2.0196]
      mrac:  [2.1738, 1.5721, 0.3454, 0.7798, 1.5810, 2.0267]
      mrafc: [0.0662, 0.0632, 0.0817, 0.0101, 0.0121, 0.0399]
    notes:
      - "In the authors' code the noisy angles enter the plant and the heading reference while the feedback uses the true state (process noise; scenario paper_noise_authors); paper_noise models sensor noise instead."
