name: sengupta_fig4
description: >
  Sengupta Fig. 4: periapsis epoch, r_p = 7100 km, e = 0.2, rho0 = 10 km, rho1 = 0.5, rho2 = 0.1, rho3 = 1.2, alpha = beta = 0, 5 orbits, two-body. Uncorrected vs --method sengupta.
body: earth_twobody
chief:
  elements: {a_km: 8875.000000, e: 0.2, i_deg: 45.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: deputy
    th_geometry: {rho0_km: 10.0, rho1: 0.5, rho2: 0.1, rho3: 1.2, alpha_deg: 0.0, beta_deg: 0.0}
propagate: {model: truth, orbits: 5, samples: 200}
