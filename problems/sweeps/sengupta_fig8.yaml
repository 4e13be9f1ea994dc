name: sengupta_fig8
description: >
  Sengupta, Sharma, Vadali, Fig. 8 (effect of nonlinearity and eccentricity on the error): the
  second-order periodicity correction (Eq. 40, --method sengupta) applied to the periodic TH
  initial conditions of Eq. 21 (rho1 = 0.5, rho2 = 0.1, rho3 = 1.2, alpha = beta = 0, epoch at
  periapsis), propagated 10 chief periods in the two-body ECI model; the drift index of Eq. 50
  against the TH nominal, in % of rho0, for rho0 = 1 ... 50 km and e = 0 ... 0.9 with the
  periapsis radius held at 7100 km (a = rp / (1 - e), as in the paper). Paper: under 1 % up to
  rho0 = 30 km for moderate e, rising markedly for e >= 0.8.
base: ../sengupta_fig4.yaml
set:
  chief.elements: {rp_km: 7100.0, e: 0.0, i_deg: 45.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
grid:
  chief.elements.e: [0.0, 0.2, 0.4, 0.6, 0.8, 0.9]
  deputies[0].th_geometry.rho0_km: [1.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0]
task: correct
options: {method: sengupta, verify_orbits: 10, verify_models: [truth]}
metrics:
  drift_index_pct: deputies[0].verify.truth.drift_index_th_nominal_pct
  drift_index_uncorrected_pct: deputies[0].verify.truth.before.drift_index_th_nominal_pct
  drift_m_per_orbit: deputies[0].verify.truth.along_track_drift_m_per_orbit
  dv_mps: deputies[0].dv_norm_mps
plots:
  - {x: "deputies[0].th_geometry.rho0_km", y: drift_index_pct, series: chief.elements.e, logy: true, hline: 1.0,
     title: "Sengupta Fig. 8: drift index (Eq. 50) after 10 periods, corrected ICs (Eq. 40)"}
  - {x: "deputies[0].th_geometry.rho0_km", y: drift_index_uncorrected_pct, series: chief.elements.e, logy: true, hline: 1.0,
     title: "Uncorrected (linear TH, Eq. 21) ICs: drift index after 10 periods"}
