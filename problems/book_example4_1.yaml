name: book_example4_1
description: >
  Book Example 4.1 (energy matching, Eq. 4.37-4.38), normalized units (a0 = mu = 1): chief with
  e0 = 0.1 at periapsis; deputy y = 0, z = 0.1, x' = 0.02, y' = 0.02, z' = 0; find x(0).
  Run: formopt correct problems/book_example4_1.yaml --method energy --solve-for x
  (real roots -0.01127 and -1.8059 as printed; the unrounded root is -0.0112664930...).
  x below is only the starting value; the root closest to it is kept.
body: normalized
chief:
  elements: {a_km: 1.0, e: 0.1, i_deg: 30.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: deputy
    lvlh: {r_km: [0.0, 0.0, 0.1], v_kms: [0.02, 0.02, 0.0]}
propagate: {model: nonlinear, orbits: 2, samples: 200}
