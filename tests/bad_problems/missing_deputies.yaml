# expect: deputies
name: x
chief:
  elements: {a_km: 7078.0, e: 0.001, i_deg: 98.2, raan_deg: 0, argp_deg: 0, f_deg: 0}
