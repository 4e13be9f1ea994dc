name: ginn_example4
description: >
  Ginn Example 4 (perturbed HCW, Vaddi-Vadali-Alfriend correction, Eq. 4.20-4.32): the thesis' chief and the two Example 4 deputies given by their HCW geometry (Table 4.1), so the ICs follow the problem's mean motion. Run: formopt correct problems/ginn_example4.yaml --method vaddi --verify-orbits 5 (the correction removes the secular along-track drift of second-order differential gravity; the printed Eq. 4.32 is a factor 2 too small, ERRATA).
body: earth_jgm2
chief:
  eci: {r_km: [8000.0, 0.0, 0.0], v_kms: [0.0, 5.7821430, 4.04870010]}
deputies:
  - name: deputy1
    hcw_geometry: {A_km: 5.0, alpha_deg: 0.0, B_km: 10.0, beta_deg: 0.0}
  - name: deputy2
    hcw_geometry: {A_km: 5.0, alpha_deg: 90.0, B_km: 10.0, beta_deg: 90.0}
propagate: {model: nonlinear, orbits: 5, samples: 200}
