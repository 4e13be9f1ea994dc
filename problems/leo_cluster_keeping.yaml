name: leo_cluster_keeping
description: >
  LEO cluster, 30 days of passive J2 formation keeping. Chief a = 7078 km (700 km altitude),
  e = 0.001, i = 98 deg (sun-synchronous-like: RAAN rate 0.963 deg/day), epoch at perigee on the
  ascending node. Four deputies on projected-circular relative orbits (HCW velocities, Ginn
  Example 3) of 0.5, 1, 1.5 and 2 km at phases 0, 90, 180 and 270 deg. Formulation: shooting in
  the J2 truth model for drift-free initial conditions (one insertion impulse per deputy, all
  three velocity components free, minimum insertion dv), the constraint being a zero
  least-squares slope of the per-orbit mean of y over 2 orbits at 200 RK4 steps per orbit; the
  design is then flown in truth over 438 orbits (30.0 days) and must keep the secular
  along-track drift below 5 cm/orbit there. Why not a 30-day NLP: 438 orbits of truth RK4 in one
  NLP took 1.8 min and 2.8 GB to build at only 50 steps/orbit (measured), a cvodes single shooting
  over 438 orbits did not finish in 12 min, and the 2-orbit constraint already predicts the
  30-day slope to 2 cm/orbit (measured), so the long span is spent where it is cheap: the truth
  re-propagation (0.6 s per deputy for 438 orbits). What J2 does to this cluster and is not
  removed by an initial-condition design: the deputies whose cross-track motion comes from an
  inclination difference (phases 90 and 270 deg) see a differential nodal precession
  (d(RAAN rate)/di = -tan(i) RAAN rate, large near polar orbits), so their cross-track amplitude
  grows from 1 to 3.7 km and from 2 to 7.4 km in 30 days; cancelling that needs out-of-plane
  burns, not a drift-free initial state (see docs/missions.md).
body: earth_jgm2
chief:
  elements: {a_km: 7078.0, e: 0.001, i_deg: 98.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: pco0.5km_a0
    projected_circular: {rho_km: 0.5, alpha_deg: 0.0}
  - name: pco1km_a90
    projected_circular: {rho_km: 1.0, alpha_deg: 90.0}
  - name: pco1.5km_a180
    projected_circular: {rho_km: 1.5, alpha_deg: 180.0}
  - name: pco2km_a270
    projected_circular: {rho_km: 2.0, alpha_deg: 270.0}
propagate: {model: truth, orbits: 438, samples: 50}
design:
  type: shooting
  description: drift-free insertion of every deputy, designed in J2 truth over 2 orbits, verified in truth over 30 days
  model: truth
  warm_start: ss
  horizon_orbits: 2
  free: [vx, vy, vz]
  objective: insertion_dv
  steps_per_orbit: 200
  verify_orbits: 438
  truth_check: {drift_m_per_orbit: 0.05}
