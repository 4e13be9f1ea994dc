name: heo_pair
description: >
  HEO pair of the MMS class (Sengupta et al., introduction: apogee ~12 Re, perigee ~1.2 Re,
  e ~ 0.8). Chief a = 42520.913 km, e = 0.8 (apogee 12.0 Re, perigee 1.333 Re = 2126 km
  altitude), i = 28 deg, period 24.2 h; epoch and insertion at apogee (f = 180 deg), where
  maneuvers are cheapest. One deputy on the paper's periodic Tschauner-Hempel orbit (rho0 = 10
  km, rho1 = 0.5, rho2 = 0.1, rho3 = 1.2, alpha = beta = 0: 10 x 50 x 40 km at apogee). Body: the
  J2 Earth, because at a 1.33 Re perigee J2 dominates the pair's drift: the Keplerian designs
  (Sengupta's second-order correction, exact energy matching) drift by 1.6 mm/orbit in two-body
  truth but by -129 m/orbit (-3.9 km in 30 days) in J2 truth. Formulation: shooting in the J2
  truth model (vx, vy, vz free, minimum insertion dv), warm-started from the Sengupta
  correction, zero least-squares slope of the per-orbit mean of y over 2 orbits; 1000 RK4 steps
  per orbit (uniform in time: 400 leave the perigee passage under-resolved, 10.6 m/orbit in
  truth, measured); verified in truth over 30 orbits (30.3 days). Why the apogee epoch also
  matters to the numbers: formopt's "orbit" is the chief's osculating period at the epoch; at
  apogee it equals the anomalistic period to 0.5 s, at perigee it is 397 s (0.46 %) longer
  under J2 and the per-orbit means then slide against the motion (a pseudo-drift of ~2.6
  m/orbit, see docs/missions.md). What the zero mean-drift design does not hold: the pair's
  anomalistic periods still differ, which at e = 0.8 shows as a radial oscillation growing
  from 5.1 to 13.4 km in 30 days (the Sengupta design keeps 5.0 km but drifts 3.75 km).
body: earth_jgm2
chief:
  elements: {a_km: 42520.9133, e: 0.8, i_deg: 28.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 180.0}
deputies:
  - name: deputy
    th_geometry: {rho0_km: 10.0, rho1: 0.5, rho2: 0.1, rho3: 1.2, alpha_deg: 0.0, beta_deg: 0.0}
propagate: {model: truth, orbits: 30, samples: 400}
design:
  type: shooting
  description: drift-free insertion at apogee, designed in J2 truth over 2 orbits, verified in truth over 30 days
  model: truth
  warm_start: sengupta
  horizon_orbits: 2
  free: [vx, vy, vz]
  objective: insertion_dv
  steps_per_orbit: 1000
  verify_orbits: 30
  truth_check: {drift_m_per_orbit: 0.1}
