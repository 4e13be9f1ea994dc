name: book_example4_2_nlp
description: >
  Book Example 4.2 as an NLP (normalized units, mu = a0 = 1): chief on an e = 0.1 orbit starting
  at periapsis; deputy = Example 4.1's nominal 1:1 state with the unrounded energy-matching root
  x(0) = -0.0112664927 (ERRATA) plus the initialization errors of Eq. 4.57. One impulse after one
  chief period (t = 2 pi normalized time) restores energy matching (Eq. 4.40) at minimum Delta-v:
  the optimum must equal the closed form of Eq. 4.55-4.56 (Delta-v = 0.0036353, Eq. 4.60-4.61).
  "m/s" in the results are 1e-3 normalized units.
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
  impulses: {count: 1, times_orbits: [1.0]}
  requirement: {type: energy_match}
  steps_per_orbit: 1000
