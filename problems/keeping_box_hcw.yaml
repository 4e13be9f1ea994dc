name: keeping_box_hcw
description: >
  Box keeping in HCW about a circular 7000 km chief (two-body Earth): a deputy meant for the 1 km
  projected-circular orbit (alpha = 0) starts with initialization errors (+10 m radial,
  +5 mm/s along-track) and must stay within 20 m of the reference relative orbit (the given
  state with the HCW no-drift correction, i.e. the requested geometry) from 0.5 to 3 orbits,
  using two impulses at t = 0 and t = 0.5 orbit.
body: earth_twobody
chief:
  elements: {a_km: 7000.0, e: 0.0, i_deg: 45.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: deputy1
    lvlh: {r_km: [0.51, 0.0, 1.0], v_kms: [0.0, -0.00107300761287251, 0.0]}
design:
  type: keeping
  model: hcw
  warm_start: hcw
  horizon_orbits: 3
  impulses: {count: 2, times_orbits: [0.0, 0.5]}
  requirement: {type: box, tolerance_km: 0.015, samples_per_orbit: 40}
  target: {lvlh: {r_km: [0.5, 0.0, 1.0], v_kms: [0.0, -0.001078007612872506, 0.0]}}
  steps_per_orbit: 200
