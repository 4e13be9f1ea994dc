name: sengupta_fig3
description: >
  Sengupta Fig. 3: epoch at periapsis, r_p = 7100 km, e = 0.05, rho0 = 10 km, alpha = beta = 0, rho1 = 2 rho3 = 1, rho2 = 0 (Eq. 21 ICs, linear periodicity only), 20 orbits, two-body. Uncorrected vs --method sengupta (Eq. 40).
body: earth_twobody
chief:
  elements: {a_km: 7473.684211, e: 0.05, i_deg: 45.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: deputy
    th_geometry: {rho0_km: 10.0, rho1: 1.0, rho2: 0.0, rho3: 0.5, alpha_deg: 0.0, beta_deg: 0.0}
propagate: {model: truth, orbits: 20, samples: 200}
