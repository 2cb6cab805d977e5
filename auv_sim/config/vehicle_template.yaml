# Vehicle file template for auv_sim (load with auv_sim.Vehicle.from_yaml(path)).
#
# Copy this file, replace the numbers with your vehicle's, and keep every required field: a missing,
# misspelt or out-of-range field stops the loader with a ConfigError naming it (e.g.
# "vehicle.inertia.Ixx"). The numbers below are the paper AUV's (same as paper_auv.yaml), so this
# template is itself a valid vehicle file.
#
# Model (MODEL.md sections 1-2, Fossen):  eta' = J(eta) nu,
#   M nu' = -C(nu) nu - D(nu) nu - g(eta) + T f_sat + tau_ext,   M = M_RB - M_A.
# Frames: body FRD (x forward, y starboard, z down); world NED. All positions are body-frame
# coordinates (m) relative to the body origin CO, the point whose position/velocity the state holds.
# Units: SI (kg, m, s, N, N m, rad).
vehicle:
  # Free-form label, shown in logs.
  name: paper_auv

  # Dry mass m (kg, > 0). Weight W = mass * gravity.
  mass: 18.04
  # Gravitational acceleration g (m/s^2, > 0).
  gravity: 9.81
  # Water density rho (kg/m^3, > 0); used with displaced_volume.
  water_density: 1000.0

  # Buoyancy B. Give at most ONE of:
  #   buoyancy: B in N (>= 0), e.g. 176.5 for a vehicle 0.5 N heavy;
  #   displaced_volume: hull volume in m^3 (> 0), B = water_density * gravity * displaced_volume.
  # Leave both null for a neutrally buoyant vehicle (B = W).
  buoyancy: null
  displaced_volume: null

  # Rigid-body inertia tensor about CO (kg m^2). Ixx, Iyy, Izz > 0 (required); products of inertia
  # optional (default 0), I_o = [[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]] must be
  # positive definite. M_RB = [[m I3, -m S(r_G)], [m S(r_G), I_o]].
  inertia:
    Ixx: 0.04933
    Iyy: 3.97806
    Izz: 3.98686
    Ixy: 0.0
    Ixz: 0.0
    Iyz: 0.0

  # Centre of gravity r_G and centre of buoyancy r_B, [x, y, z] in m. With z down, r_G below r_B
  # (z_G > z_B) makes roll and pitch statically stable.
  center_of_gravity: [0.0053, 0.0, 0.0083]
  center_of_buoyancy: [0.0053, 0.0, 0.0]

  # Added-mass derivatives (hydrodynamic derivative convention: X_udot = dX/du', so the diagonal ones
  # are <= 0). Matrix M_A (0 elsewhere): row 1 X_udot at u; row 2 Y_vdot at v, Y_rdot at r; row 3
  # Z_wdot at w, Z_qdot at q; row 4 K_pdot at p; row 5 M_wdot at w, M_qdot at q; row 6 N_vdot at v,
  # N_rdot at r. The loader checks that M = M_RB - M_A is positive definite. All ten are required
  # (write 0.0 for a term your vehicle lacks).
  added_mass:
    X_udot: -7.216
    Y_vdot: -29.0
    Y_rdot: 1.0
    Z_wdot: -30.0
    Z_qdot: -0.5
    K_pdot: -1.0
    M_wdot: -0.5
    M_qdot: -4.0
    N_vdot: 1.0
    N_rdot: -10.0

  damping:
    # Quadratic damping derivatives (X_uu = dX/d(|u|u)); D(nu) of eq. 7: D11 = -X_uu|u|,
    # D22 = -Y_vv|v|, D33 = -Z_ww|w|, D44 = -K_pp|p|, D53 = -M_ww|w|, D55 = -M_qq|q|,
    # D62 = -N_vv|v|, D66 = -N_rr|r|. Diagonal ones (X_uu Y_vv Z_ww K_pp M_qq N_rr) must be <= 0;
    # the coupling ones (M_ww, N_vv) may have either sign. All eight required.
    quadratic:
      X_uu: -40.0
      Y_vv: -200.0
      Z_ww: -250.0
      K_pp: -0.07
      M_ww: -20.0
      M_qq: -70.0
      N_vv: 14.0
      N_rr: -55.0
    # Optional linear damping derivatives (X_u = dX/du), same layout: D_L11 = -X_u, D_L22 = -Y_v,
    # D_L33 = -Z_w, D_L44 = -K_p, D_L53 = -M_w, D_L55 = -M_q, D_L62 = -N_v, D_L66 = -N_r.
    # Each defaults to 0 (the paper AUV has none); diagonal ones must be <= 0.
    linear:
      X_u: 0.0
      Y_v: 0.0
      Z_w: 0.0
      K_p: 0.0
      M_w: 0.0
      M_q: 0.0
      N_v: 0.0
      N_r: 0.0

  # Fixed thrusters, in the order the thrust vector f uses (the paper: port, stbd, fore_h, aft_h,
  # fore_v, aft_v). Each:
  #   name: unique label;
  #   position: [x, y, z] of the point where the force acts (m, body frame);
  #   direction: unit vector [dx, dy, dz] of a positive thrust (norm 1 within 1e-9);
  #   limit: saturation magnitude (N, > 0), |f_i| <= limit.
  # Column i of the allocation matrix T is [d_i; r_i x d_i]. Six thrusters spanning all six axes give
  # an invertible T; any other set is allocated with the pseudo-inverse of T.
  thrusters:
    - {name: port,   position: [0.0,   -0.2,  -0.002], direction: [1.0, 0.0, 0.0], limit: 1.75}
    - {name: stbd,   position: [0.0,    0.2,  -0.002], direction: [1.0, 0.0, 0.0], limit: 1.75}
    - {name: fore_h, position: [0.04,   0.0,  -0.04],  direction: [0.0, 1.0, 0.0], limit: 1.75}
    - {name: aft_h,  position: [-0.04,  0.0,   0.04],  direction: [0.0, 1.0, 0.0], limit: 1.75}
    - {name: fore_v, position: [0.327,  0.0,   0.0],   direction: [0.0, 0.0, 1.0], limit: 1.75}
    - {name: aft_v,  position: [-0.510, 0.0,   0.0],   direction: [0.0, 0.0, 1.0], limit: 1.75}
