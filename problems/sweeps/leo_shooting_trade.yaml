name: leo_shooting_trade
description: >
  Trade of the drift-free insertion in J2 truth against inclination and formation size: a
  projected-circular relative orbit (HCW velocities for the chief's mean motion) about a
  near-circular LEO chief (a = 7078 km, e = 0.001), corrected by truth shooting (velocity only,
  zero secular along-track drift over 2 orbits, warm-started from the Schweighart-Sedwick
  correction) and verified over 10 orbits in truth. Collected: the insertion change |dv| (m/s)
  and the truth drift after it, beside the same two numbers for the analytical ss correction,
  and Ipopt's iterations. One NLP serves every case of a worker (the chief enters as parameters).
base: ../sso_leo_shooting.yaml
set:
  deputies[0]: {name: pco, projected_circular: {rho_km: 1.0, alpha_deg: 0.0}}
  design.verify_orbits: 10
  design.warm_start: ss          # named: the trade collects this method's numbers (truth's default is sengupta)
grid:
  chief.elements.i_deg: [28.5, 45.0, 63.4, 80.0, 98.2]
  deputies[0].projected_circular.rho_km: [0.5, 1.0, 2.0, 5.0]
task: solve
metrics:
  dv_mps: total_dv_mps
  truth_drift_m_per_orbit: deputies[0].truth.along_track_drift_m_per_orbit
  ss_dv_mps: deputies[0].analytical.total_dv_mps
  ss_drift_m_per_orbit: deputies[0].analytical.truth.along_track_drift_m_per_orbit
  iterations: solver.iterations
plots:
  - {x: chief.elements.i_deg, y: dv_mps, series: "deputies[0].projected_circular.rho_km", logy: true,
     title: "Drift-free insertion in J2 truth: |dv| against inclination, per formation size"}
  - {x: chief.elements.i_deg, y: ss_drift_m_per_orbit, series: "deputies[0].projected_circular.rho_km",
     title: "The analytical ss correction flown in truth: along-track drift (m/orbit)"}
