# Controller defaults (the paper profile, MODEL.md section 5). Loaded by
# auv_control.controller_factory.load_controller_config (typed; unknown keys are errors).
# period: null = integrate internal dynamics over the measured time between update calls
#         (explicit Euler, deferred one call); a number = fixed step in s.
# reference.heading: "authors" = atan2(2.5 - x, y - 0) at the law's own position (LQR/MRAC plant
#   or model position, MRAFC reference-model position); "guidance" = eta_ref[5] as given.
# reference.velocity: "zero" (paper) or "feedforward" (nu_ref from the guidance).
controllers:
  lqr:
    q_position: 1.0e+8
    q_velocity: 1.0e+4
    r: 1.0
    design_yaw: 3.141592653589793
    reference: {heading: authors, heading_center: [2.5, 0.0], velocity: zero}
  mrac:
    wn: 5.0
    zeta: 1.0
    tau_f: 2.7
    dh: 0.27
    gamma_e: 400.0
    gamma_x: 0.75
    gamma_u: 17.0
    compensator_input: achieved   # the compensator sees the saturated u the plant gets (authors saturate inside the controller, MODEL.md 2)
    heading_position: model       # where the "authors" heading is evaluated: model or plant
    period: null
    max_step: 0.1
    reference: {heading: authors, heading_center: [2.5, 0.0], velocity: zero}
  mrafc:
    gains: paper                  # "paper" = authors' saved K_j*, P; "lmi" = our verified synthesis
    kp: 0.05
    kd: 0.05
    adaptation_gain: 1.0          # scales eq. 37-38 (0: fixed fuzzy state feedback)
    period: null
    max_step: 0.1
    lmi: {decay_rate: 0.5, gain_bound: null, cache_dir: null}
    reference: {heading: authors, heading_center: [2.5, 0.0], velocity: zero}
