name: tandemx_helix_receding
description: >
  The TanDEM-X-like helix of tandemx_helix_90d (a = 6892 km SSO, 300 m radial / 400 m
  cross-track helix with parallel e/i vectors, box 5 m radial / 30 m along-track / 5 m
  cross-track about the nominal helix, two manoeuvre phases per orbit, radial / cross-track
  distance >= 150 m) kept one day in receding horizon under TanDEM-X-like errors: plan three
  orbits, execute one, replan from the estimated state; manoeuvres executed with 1 % (1-sigma)
  magnitude and 1 deg pointing errors, relative navigation known to 1 m and 1 mm/s (1-sigma per
  LVLH axis, drawn at every replanning). 100 Monte Carlo runs on the local process pool
  (`formopt solve ... --workers N`): the distribution of the Δv per day and of the box error per
  axis (receding_distributions.png, receding_envelope.png). With every error zero the closed
  loop reproduces the one-plan optimum (tests/test_receding.py).
body: earth_jgm2
chief:
  elements: {a_km: 6892.0, e: 0.0, i_deg: 97.4544, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: helix
    hcw_geometry: {A_km: 0.3, alpha_deg: 90.0, B_km: 0.4, beta_deg: 0.0}
design:
  type: keeping
  model: truth
  warm_start: none
  horizon_days: 1
  impulses: {every_orbits: 0.5}
  requirement:
    type: box
    reference: nominal
    tolerance_km: {radial: 0.005, along_track: 0.030, cross_track: 0.005}
    samples_per_orbit: 20
  safety: {min_rn_separation_km: 0.150}
  steps_per_orbit: 200
  mode: receding
  receding:
    plan_orbits: 3
    execute_orbits: 1
    runs: 100
    seed: 2026
    errors: {maneuver_magnitude_pct: 1.0, maneuver_pointing_deg: 1.0, nav_position_m: 1.0, nav_velocity_mmps: 1.0}
