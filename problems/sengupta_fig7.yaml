name: sengupta_fig7
description: >
  Sengupta Fig. 7 (energy-matching criterion): a = 40000 km, rho0 = 10 km, epoch at periapsis,
  here at e = 0.8 (e = 0.9 puts the perigee at 4000 km, below the surface, which formopt
  rejects; the library test of Fig. 7 goes to e = 0.9 in pure two-body): the corrected ICs (--method sengupta) match the semi-major axes
  to the millimetre level (sma_difference_m), the linear ones (--method th) by hundreds of metres.
body: earth_twobody
chief:
  elements: {a_km: 40000.0, e: 0.8, i_deg: 45.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: deputy
    th_geometry: {rho0_km: 10.0, rho1: 0.5, rho2: 0.1, rho3: 1.2, alpha_deg: 0.0, beta_deg: 0.0}
propagate: {model: truth, orbits: 3, samples: 400}
