# expect: deputies[0].eci
name: x
chief:
  elements: {a_km: 7078.0, e: 0.001, i_deg: 98.2, raan_deg: 0, argp_deg: 0, f_deg: 0}
deputies:
  - name: d1
    eci: {r_km: [1000, 0, 0], v_kms: [0, 7.0, 0]}
