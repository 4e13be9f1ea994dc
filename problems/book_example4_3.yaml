name: book_example4_3
description: >
  Book Example 4.3 (libration about a circular chief, Eq. 4.74-4.79), normalized units. The
  printed x(0) = -0.005019 satisfies Eq. 4.79 only to 5e-5 (ERRATA: it is the root with z left
  out of the distance); the root of Eq. 4.79 as printed is -0.0050441:
  formopt correct problems/book_example4_3.yaml --method energy --solve-for x
body: normalized
chief:
  elements: {a_km: 1.0, e: 0.0, i_deg: 30.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: deputy
    lvlh: {r_km: [-0.005019, 0.01, 0.01], v_kms: [0.01, 0.01, 0.0]}
propagate: {model: nonlinear, orbits: 1, samples: 400}
