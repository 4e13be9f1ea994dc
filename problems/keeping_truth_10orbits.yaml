name: keeping_truth_10orbits
description: >
  Formation keeping in the J2 truth model over 10 orbits: Ginn's deputy 1 with initialization
  errors (+20 m radial, +1 cm/s along-track) must have no secular along-track drift after its
  last impulse. Two impulses at t = 0 and t = 0.5 orbit. Compared with the analytical one-impulse
  HCW no-drift correction at t = 0 and with the exact single impulse at t = 0.
body: earth_jgm2
chief:
  eci: {r_km: [8000.0, 0.0, 0.0], v_kms: [0.0, 5.7821430, 4.04870010]}
deputies:
  - name: deputy1
    lvlh: {r_km: [5.02, 0.0, 10.0], v_kms: [0.0, -0.00881341416, 0.0]}
design:
  type: keeping
  model: truth
  warm_start: hcw
  horizon_orbits: 10
  impulses: {count: 2, times_orbits: [0.0, 0.5]}
  requirement: {type: no_drift, drift_orbits: 2}
  steps_per_orbit: 200
  truth_check: {drift_m_per_orbit: 0.05}
