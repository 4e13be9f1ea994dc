# expect: malformed YAML
name: x
chief: {elements: {a_km: 7078.0, e: 0.001
deputies:
  - name: d1
    lvlh: {r_km: [0.5, 0.0, 1.0], v_kms: [0.0, -0.001, 0.0]}
