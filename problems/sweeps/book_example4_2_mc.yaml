name: book_example4_2_mc
description: >
  Monte Carlo over initialization errors (book Section 4.3, Example 4.2 in normalized units,
  a0 = mu = 1, e = 0.1): the Example 4.1 nominal state (x(0) = -0.011266493, the energy-matching
  root; y = 0, z = 0.1, x' = y' = 0.02) with random position errors of the size of Eq. 4.57 as
  one sigma (dx, dy ~ N(0, 0.001), dz ~ N(0, 0.01)); after one chief period the optimal single
  impulse (Eq. 4.55-4.56, energy matching) restores 1:1 bounded motion. Collected: its |dv|
  (normalized) and the energy mismatch left. Example 4.2's own errors give |dv| = 0.0036353.
base: ../book_example4_2.yaml
set:
  deputies[0].lvlh.r_km: [-0.011266492712201, 0.0, 0.1]
monte_carlo:
  n: 400
  seed: 42
  perturb:
    deputies[0].lvlh.r_km[0]: {normal: 0.001}
    deputies[0].lvlh.r_km[1]: {normal: 0.001}
    deputies[0].lvlh.r_km[2]: {normal: 0.01}
task: correct
options: {method: energy, at_orbits: 1}
metrics:
  dv: deputies[0].dv_norm_mps
  energy_mismatch_after: deputies[0].predicted.energy_mismatch_after
plots:
  - {x: dv, y: dv, title: "Book Ex. 4.2 Monte Carlo: optimal single-impulse |dv| after one orbit (1e-3 normalized units)"}
  - {x: "deputies[0].lvlh.r_km[0]", y: dv, title: "|dv| against the radial position (nominal -0.011266)"}
