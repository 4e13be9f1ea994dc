name: book_example4_2_free_time
description: >
  Book Example 4.2 with the impulse time free over one chief orbit: the optimum moves to the
  deputy's periapsis (GVE, book Eq. 4.71-4.73) with a lower Delta-v than at t = one period.
body: normalized
chief:
  elements: {a_km: 1.0, e: 0.1, i_deg: 30.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: deputy
    lvlh: {r_km: [-0.0102664927, 0.001, 0.11], v_kms: [0.02, 0.02, 0.0]}
design:
  type: keeping
  model: nonlinear
  horizon_orbits: 1
  impulses: {count: 1, free_times: true, window_orbits: [0.0, 1.0]}
  requirement: {type: energy_match}
  steps_per_orbit: 1000
