# run failure: correct --method sengupta --verify-orbits 10 (the th2 model diverges)
name: e045_f200
chief:
  elements: {a_km: 12000.0, e: 0.45, i_deg: 45.0, raan_deg: 0, argp_deg: 0, f_deg: 200}
deputies:
  - name: d1
    th_geometry: {rho0_km: 1000.0, rho1: 1.0, rho2: 0.0, rho3: 1.0}
