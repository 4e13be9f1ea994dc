# expect: chief.eci: orbit is not elliptic
name: x
chief:
  eci: {r_km: [8000, 0, 0], v_kms: [0, 11.0, 0]}
deputies:
  - name: d1
    lvlh: {r_km: [0.5, 0.0, 1.0], v_kms: [0.0, -0.001, 0.0]}
