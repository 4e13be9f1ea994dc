name: ginn_example6
description: >
  Ginn Example 6 (perturbed MHCW, Eq. 5.27-5.38, App. D): the MHCW ICs of Example 5 corrected for second-order differential gravity (y-dot_p0 from Y_p,t = 0, derived anew). Run: formopt correct problems/ginn_example6.yaml --method ss2 --verify-orbits 5
body: earth_jgm2
chief:
  eci: {r_km: [8000.0, 0.0, 0.0], v_kms: [0.0, 5.7821430, 4.04870010]}
deputies:
  - name: deputy1
    hcw_geometry: {A_km: 5.0, alpha_deg: 0.0, B_km: 10.0, beta_deg: 0.0}
  - name: deputy2
    hcw_geometry: {A_km: 5.0, alpha_deg: 90.0, B_km: 10.0, beta_deg: 90.0}
propagate: {model: truth, orbits: 5, samples: 200}
