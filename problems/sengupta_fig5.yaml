name: sengupta_fig5
description: >
  Sengupta Fig. 5: as Fig. 4 with e = 0.8 (a = 35500 km): the linear periodicity condition diverges, the second-order correction keeps the orbit bounded.
body: earth_twobody
chief:
  elements: {a_km: 35500.000000, e: 0.8, i_deg: 45.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: deputy
    th_geometry: {rho0_km: 10.0, rho1: 0.5, rho2: 0.1, rho3: 1.2, alpha_deg: 0.0, beta_deg: 0.0}
propagate: {model: truth, orbits: 5, samples: 200}
