name: hcw_joint_swap
description: >
  Two deputies on a 1 km projected-circular relative orbit, 90 deg apart in phase (alpha = 0 and
  90 deg), swap places in HCW over 0.75 orbit with three impulses each (t = 0, 0.3, 0.75 orbit),
  about a circular 7000 km chief (two-body Earth). Solved independently first (min sampled
  separation 0.54 km), then jointly with a minimum separation of 0.6 km between the deputies
  at 100 samples per orbit, warm-started from the independent solutions.
body: earth_twobody
chief:
  elements: {a_km: 7000.0, e: 0.0, i_deg: 45.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: deputyA
    lvlh:  {r_km: [0.5, 0, 1], v_kms: [0, -0.00107800761287251, 0]}
  - name: deputyB
    lvlh:  {r_km: [0, -1, 0], v_kms: [-0.000539003806436253, 0, -0.00107800761287251]}
design:
  type: reconfiguration
  model: hcw
  horizon_orbits: 0.75
  impulses: {count: 3, times_orbits: [0.0, 0.3, 0.75]}
  targets:
    deputyA: {lvlh: {r_km: [0, -1, 0], v_kms: [-0.000539003806436253, 0, -0.00107800761287251]}}
    deputyB: {lvlh: {r_km: [0.5, 0, 1], v_kms: [0, -0.00107800761287251, 0]}}
  joint: true
  min_separation_km: 0.6
  separation_samples_per_orbit: 100
  steps_per_orbit: 400
  truth_check: {position_km: 0.01}
