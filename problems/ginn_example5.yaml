name: ginn_example5
description: >
  Ginn Example 5 (Schweighart-Sedwick J2-modified HCW, Eq. 5.13-5.25): bounded MHCW ICs through the Example 4 positions. Run: formopt correct problems/ginn_example5.yaml --method ss --verify-orbits 5 (without the mean-orbit J2 term by default; --mean-orbit-term adds it, which drifts ~25.7 km/orbit against a real J2 chief, ERRATA).
body: earth_jgm2
chief:
  eci: {r_km: [8000.0, 0.0, 0.0], v_kms: [0.0, 5.7821430, 4.04870010]}
deputies:
  - name: deputy1
    hcw_geometry: {A_km: 5.0, alpha_deg: 0.0, B_km: 10.0, beta_deg: 0.0}
  - name: deputy2
    hcw_geometry: {A_km: 5.0, alpha_deg: 90.0, B_km: 10.0, beta_deg: 90.0}
propagate: {model: truth, orbits: 5, samples: 200}
