name: heo_pair_keeping_30d
description: >
  The HEO pair of heo_pair.yaml (chief a = 42520.913 km, e = 0.8, i = 28 deg, period 24.2 h,
  epoch at apogee; deputy on Sengupta's periodic Tschauner-Hempel orbit rho0 = 10 km, rho1 =
  0.5, rho2 = 0.1, rho3 = 1.2: 10 x 50 x 40 km at apogee) kept 30 days (29.7 orbits) in J2
  truth with two manoeuvres per orbit (at apogee and perigee: every 0.5 orbit from the apogee
  epoch), inside a box of 0.5 km radial, 5 km along-track and 5 km cross-track about the
  nominal TH orbit (the periodic TH solution at the chief's Kepler true anomaly advancing at its
  anomalistic mean motion in J2 truth). Without manoeuvres the zero-drift shooting design of
  heo_pair.yaml lets the radial oscillation grow from 5.1 to 13.4 km in 30 days; here it is held
  to the nominal within 0.5 km. 1000 RK4 steps per orbit (uniform in time, as heo_pair.yaml).
  Engine: formopt.nlp.keeping_scp.
body: earth_jgm2
chief:
  elements: {a_km: 42520.9133, e: 0.8, i_deg: 28.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 180.0}
deputies:
  - name: deputy
    th_geometry: {rho0_km: 10.0, rho1: 0.5, rho2: 0.1, rho3: 1.2, alpha_deg: 0.0, beta_deg: 0.0}
design:
  type: keeping
  model: truth
  warm_start: none
  horizon_days: 30
  impulses: {every_orbits: 0.5}
  requirement:
    type: box
    reference: nominal
    tolerance_km: {radial: 0.5, along_track: 5.0, cross_track: 5.0}
    samples_per_orbit: 40
  steps_per_orbit: 1000
