name: leo_cluster_keeping_30d
description: >
  The LEO cluster of leo_cluster_keeping.yaml (chief a = 7078 km, e = 0.001, i = 98 deg; four
  projected-circular deputies of 0.5, 1, 1.5 and 2 km at phases 0, 90, 180 and 270 deg) kept 30
  days in J2 truth, each deputy inside a box of 1 % of its size (the largest |r| of its nominal
  curve over one orbit: 5.6, 11.2, 16.8, 22.4 m) on all three axes about its nominal
  projected-circular orbit (the periodic HCW curve at the chief's mean argument-of-latitude rate
  in truth). Two manoeuvre phases per orbit, a quarter orbit after the chief's nodes (every 0.5
  draconitic period from 0.25: the burns keep their argument of latitude, 90 and 270 deg, over
  the 30 days; 875 impulses per deputy, in-plane and out-of-plane). The deputies at phases 90
  and 270 deg have their cross-track motion from an inclination difference: differential nodal
  precession (d(RAAN rate)/di = -tan(i) RAAN rate) would grow it from 1 to 3.7 km and from 2 to
  7.4 km in 30 days; out-of-plane burns hold it, and they must come away from the nodes: a
  burn at a node changes only the relative inclination, and two phases half an orbit apart
  never change the cross-track position at their own phases (HCW: sin(n T/2) = 0), where the
  node drift shows (measured: with the burns at the nodes the 11 m box is infeasible, and with
  burns every 0.5 osculating period from 0.25 also, after 3 days, when the burns have slid 12 deg
  away from 90 / 270 deg of argument of latitude). Box samples: 100 per orbit, the truth
  flight's own sampling, so that the box holds in truth at every flown sample (with 20 per orbit
  the truth errors went up to 1.5 % of the box beyond it between the samples).
  Engine: formopt.nlp.keeping_scp.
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
design:
  type: keeping
  model: truth
  warm_start: none
  horizon_days: 30
  impulses: {every_orbits: 0.5, offset_orbits: 0.25, unit: draconitic}
  requirement: {type: box, reference: nominal, size_fraction: 0.01, samples_per_orbit: 100}
  steps_per_orbit: 200
