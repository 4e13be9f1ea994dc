name: book_example4_2
description: >
  Book Example 4.2 (optimal single-impulse formation keeping, Eq. 4.39-4.61), normalized units:
  the Example 4.1 nominal state with the unrounded root x(0) = -0.011266493 (ERRATA: the printed
  numbers come only from the unrounded root) plus the initialization errors of Eq. 4.57
  (dx = dy = 0.001, dz = 0.01). The impulse is applied after one chief period:
  formopt correct problems/book_example4_2.yaml --method energy --at-orbits 1
  gives the state of Eq. 4.58, the impulse of Eq. 4.60 and |dv| = 0.0036353 (Eq. 4.61).
body: normalized
chief:
  elements: {a_km: 1.0, e: 0.1, i_deg: 30.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 0.0}
deputies:
  - name: deputy
    lvlh: {r_km: [-0.010266492712201, 0.001, 0.11], v_kms: [0.02, 0.02, 0.0]}
propagate: {model: nonlinear, orbits: 2, samples: 200}
