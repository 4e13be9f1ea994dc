name: ginn_example1_shooting
description: >
  Shooting in the J2 truth model for the two deputies of Ginn (2006) Example 1 (Eq. 3.34-3.36,
  offsets in km per ERRATA): the velocity components are changed as little as possible
  (weighted norm, velocities scaled by n L) so that the secular along-track drift (slope of
  the per-orbit mean of y) over 2 orbits is zero. Verified over 30 orbits in truth: the
  thesis' HCW ICs drift about 185 m/orbit (deputy 1).
body: earth_jgm2
chief:
  eci: {r_km: [8000.0, 0.0, 0.0], v_kms: [0.0, 5.7821430, 4.04870010]}
deputies:
  - name: deputy1
    eci: {r_km: [8005.0, -5.7357644, 8.1915204], v_kms: [0.0, 5.7785291, 4.046169666]}
  - name: deputy2
    eci: {r_km: [8000.0, -8.1915204, -5.7357644], v_kms: [4.4116832e-3, 5.7872039, 4.0414724]}
design:
  type: shooting
  model: truth
  horizon_orbits: 2
  free: [vx, vy, vz]
  objective: geometry
  steps_per_orbit: 200
  verify_orbits: 30
  truth_check: {drift_m_per_orbit: 0.05}
