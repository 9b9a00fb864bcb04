sim:
  dt: 0.1
  t_max: 2.0
  mode: point-mass
  arena: 10.0
  escape_band: 0.5
  home_tol: 0.3
  food_tol: 1.5
  v_eps: 1.0e-06
vehicle:
  omega_max: 3.0
  u1_margin: 1.2
  integrator: arc
  h: 0.01
  tau_omega: 0.2
  lead_max: 0.5
controller:
  kind: jiang-nijmeijer
  kind_predators: null
  paper:
    k1: 0.8
    k2: 0.5
    eps: 0.05
  kanayama:
    kx: 1.0
    ky: 2.0
    kth: 2.0
  jiang-nijmeijer:
    c1: 1.0
    gamma: 2.0
    c2: 2.0
prey:
  count: 3
  r_c: 3.0
  kappa: 0.01
  mu: 7.0
  nu: 7.0
  weights: metropolis
  r: 1.0
  lambda: 1.0
  beta: 0.3
  gamma: 1.0
  gamma_sep: 3.0
  v_max: 1.0
  r_d: 2.0
  sigma_p: 0.1
  lambda_e: 1.0
  eta: 0.5
  t_alarm: 0.3
  r_kill: 0.25
  start:
    center:
    - -6.0
    - -6.0
    spacing: 0.8
    cols: 4
    jitter: 0.1
predators:
  count: 1
  lambda: 1.3
  gamma: 0.4
  gamma_sep: 3.0
  r_p: 2.5
  r_sep: 0.8
  v_max: 1.3
  r_sense: 40.0
  r_comm: 40.0
  sigma_g: 0.1
  mu_g: 7.0
  weights: metropolis
  nu: 7.0
  estimator: q-lms
  sigma_d: 0.1
  sigma_u: 0.05
  tau_vw: 0.15
  t_intercept: 0.1
  r1: 4.0
  t_lead: 14.0
  tau_vs: 2.0
  r2: 2.5
  k_rad: 2.0
  k_slot: 2.0
  r3: 1.0
  c3_rule: away
  r_g: 2.5
  ring_tol: 1.0
  gap_tol: 0.3
  t_attack: 6.0
  t_dwell: 1.0
  r_lost: 6.0
  start:
    center:
    - 5.0
    - -6.0
    spacing: 2.0
    cols: 3
    jitter: 0.1
food:
  position:
  - 6.0
  - 6.0
