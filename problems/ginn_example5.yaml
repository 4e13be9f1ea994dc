name: ginn_example5
description: >
  Ginn Example 5 (Schweighart-Sedwick J2-modified HCW, Eq. 5.13-5.25) through the Example 4 positions. Ginn's bounded ICs (with the corrected mean-orbit J2 term) are bounded in his forced Eq. 5.21 about the mean reference orbit: formopt correct problems/ginn_example5.yaml --method ss_mean --verify-orbits 5 (model ss_mean; about 25.7 km/orbit against a real J2 chief, ERRATA). --method ss gives the ICs bounded relative to the real chief (model ss, the homogeneous MHCW: ydot = -2 n c x).
body: earth_jgm2
chief:
  eci: {r_km: [8000.0, 0.0, 0.0], v_kms: [0.0, 5.7821430, 4.04870010]}
deputies:
  - name: deputy1
    hcw_geometry: {A_km: 5.0, alpha_deg: 0.0, B_km: 10.0, beta_deg: 0.0}
  - name: deputy2
    hcw_geometry: {A_km: 5.0, alpha_deg: 90.0, B_km: 10.0, beta_deg: 90.0}
propagate: {model: truth, orbits: 5, samples: 200}
