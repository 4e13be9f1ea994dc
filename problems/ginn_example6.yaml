name: ginn_example6
description: >
  Ginn Example 6 (perturbed MHCW, Eq. 5.27-5.38, App. D, D.25 with the errata): Example 5's ICs corrected for second-order differential gravity, bounded in the forced Eq. 5.27 about the mean reference orbit: formopt correct problems/ginn_example6.yaml --method ss2_mean --verify-orbits 5 (model ss2_mean). --method ss2 is the same correction derived for the motion relative to the real chief (model ss2: Eq. 5.27 without its J2 forcing).
body: earth_jgm2
chief:
  eci: {r_km: [8000.0, 0.0, 0.0], v_kms: [0.0, 5.7821430, 4.04870010]}
deputies:
  - name: deputy1
    hcw_geometry: {A_km: 5.0, alpha_deg: 0.0, B_km: 10.0, beta_deg: 0.0}
  - name: deputy2
    hcw_geometry: {A_km: 5.0, alpha_deg: 90.0, B_km: 10.0, beta_deg: 90.0}
propagate: {model: truth, orbits: 5, samples: 200}
