name: tandemx_helix_90d
description: >
  TanDEM-X-like helix kept 90 days in J2 truth. Chief a = 6892 km, e = 0, sun-synchronous
  (i = 97.4544 deg: RAAN rate 360 deg / 365.2422 days with JGM-2 J2), epoch on the ascending
  node. Deputy on a helix of 300 m radial and 400 m cross-track amplitude with parallel
  relative e/i vectors: hcw_geometry A = 0.3 km, alpha = 90 deg (x = -A sin u, y = -2A cos u),
  B = 0.4 km, beta = 0 (z = B cos u: extreme at the chief's nodes, i.e. cross-track motion from
  a node offset, no inclination difference, as J2-stable helices have it), so the radial and
  cross-track separations are never zero together (nominal minimum radial/cross-track distance
  300 m). Kept inside a box of 5 m radial, 30 m along-track, 5 m cross-track about the nominal
  helix (its periodic HCW curve at the chief's mean argument-of-latitude rate in truth), with
  manoeuvres at two phases per orbit (every 0.5 orbit: 2731 impulses) and the radial /
  cross-track distance >= 150 m at every box sample. Engine: formopt.nlp.keeping_scp.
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
  horizon_days: 90
  impulses: {every_orbits: 0.5}
  requirement:
    type: box
    reference: nominal
    tolerance_km: {radial: 0.005, along_track: 0.030, cross_track: 0.005}
    samples_per_orbit: 20
  safety: {min_rn_separation_km: 0.150}
  steps_per_orbit: 200
