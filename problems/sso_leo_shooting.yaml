name: sso_leo_shooting
description: >
  Sun-synchronous LEO chief (a = 7078 km, e = 0.001, i = 98.2 deg, at perigee on the node) and a
  1 km projected-circular relative orbit with HCW velocities (x = rho/2 cos a, y = -rho sin a,
  z = rho cos a, a = 0; vy = -rho n). Shooting in J2 truth removes the secular along-track drift;
  verified over 30 orbits.
body: earth_jgm2
chief:
  elements: {a_km: 7078.0, e: 0.001, i_deg: 98.2, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: pco1km
    lvlh: {r_km: [0.5, 0.0, 1.0], v_kms: [0.0, -0.0010602372302363635, 0.0]}
design:
  type: shooting
  model: truth
  horizon_orbits: 2
  free: [vx, vy, vz]
  steps_per_orbit: 200
  verify_orbits: 30
  truth_check: {drift_m_per_orbit: 0.05}
