# expect: chief
name: x
deputies:
  - name: d1
    lvlh: {r_km: [0.5, 0.0, 1.0], v_kms: [0.0, -0.001, 0.0]}
