name: hcw_reconfig_1to2km
description: >
  Two-impulse reconfiguration in HCW from a 1 km projected-circular relative orbit (alpha = 0) to
  a 2 km one (alpha = 30 deg) over 0.75 orbit, about a circular 7000 km chief (two-body Earth).
  With fixed times the NLP has a unique feasible point: the closed-form HCW STM solution.
  Flown in the two-body truth model the HCW design misses the target by the HCW linearization
  error, which the truth check bounds.
body: earth_twobody
chief:
  elements: {a_km: 7000.0, e: 0.0, i_deg: 45.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: deputy1
    lvlh: {r_km: [0.5, 0.0, 1.0], v_kms: [0.0, -0.001078007612872506, 0.0]}
design:
  type: reconfiguration
  model: hcw
  horizon_orbits: 0.75
  impulses: {count: 2, times_orbits: [0.0, 0.75]}
  target:
    lvlh: {r_km: [0.8660254037844387, -1.0, 1.7320508075688774],
           v_kms: [-0.0005390038064362529, -0.0018671639564412218, -0.0010780076128725058]}
  steps_per_orbit: 1000
  truth_check: {position_km: 0.01}
