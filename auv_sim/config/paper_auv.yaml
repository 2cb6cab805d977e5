# The paper's AUV (MODEL.md sections 1-2): the default vehicle of auv-mrafc.
# Schema and units: see vehicle_template.yaml next to this file (same fields, with comments).
# Frames: body FRD (x forward, y starboard, z down), positions relative to the body origin CO.
vehicle:
  name: paper_auv
  mass: 18.04                 # kg
  gravity: 9.81               # m/s^2
  water_density: 1000.0       # kg/m^3
  buoyancy: null              # null: neutrally buoyant, B = W = m g (MODEL.md section 1)
  inertia:                    # kg m^2, about CO, no products of inertia
    Ixx: 0.04933
    Iyy: 3.97806
    Izz: 3.98686
  center_of_gravity: [0.0053, 0.0, 0.0083]    # r_G, m
  center_of_buoyancy: [0.0053, 0.0, 0.0]      # r_B, m
  added_mass:                 # derivatives (M = M_RB - M_A); X_udot = -0.4 m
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
    quadratic:                # eq. 7; no linear damping on this vehicle
      X_uu: -40.0
      Y_vv: -200.0
      Z_ww: -250.0
      K_pp: -0.07
      M_ww: -20.0
      M_qq: -70.0
      N_vv: 14.0
      N_rr: -55.0
  # Six thrusters in the order [port, stbd, fore_h, aft_h, fore_v, aft_v]. Each column of T is
  # [d; r x d]; these positions reproduce MODEL.md section 2's matrix exactly (zp = -0.002,
  # yp = 0.2, x_h = 0.04, x_fv = 0.327, x_av = 0.510). Position components that do not enter
  # r x d (the one along d) are set to 0.
  #   port  d=(1,0,0):  r x d = (0, r_z, -r_y)      -> r = (0, -yp, zp)
  #   fore_h d=(0,1,0): r x d = (-r_z, 0, r_x)      -> r = (x_h, 0, -x_h)
  #   fore_v d=(0,0,1): r x d = (r_y, -r_x, 0)      -> r = (x_fv, 0, 0)
  thrusters:
    - {name: port,   position: [0.0,   -0.2,  -0.002], direction: [1.0, 0.0, 0.0], limit: 1.75}
    - {name: stbd,   position: [0.0,    0.2,  -0.002], direction: [1.0, 0.0, 0.0], limit: 1.75}
    - {name: fore_h, position: [0.04,   0.0,  -0.04],  direction: [0.0, 1.0, 0.0], limit: 1.75}
    - {name: aft_h,  position: [-0.04,  0.0,   0.04],  direction: [0.0, 1.0, 0.0], limit: 1.75}
    - {name: fore_v, position: [0.327,  0.0,   0.0],   direction: [0.0, 0.0, 1.0], limit: 1.75}
    - {name: aft_v,  position: [-0.510, 0.0,   0.0],   direction: [0.0, 0.0, 1.0], limit: 1.75}
