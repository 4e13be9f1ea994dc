name: ginn_example1
description: >
  Ginn (2006) Example 1: chief on a circular 8000 km orbit at i = 35 deg starting at the node
  (Eq. 3.34) and two deputies on HCW bounded ICs of a 10 km formation (Eq. 3.35-3.36), with the
  along-track / cross-track ECI position offsets in km (printed 1000x too small, see ERRATA).
  Propagated in the J2 truth model (Eq. 3.27-3.33).
body: earth_jgm2
chief:
  eci: {r_km: [8000.0, 0.0, 0.0], v_kms: [0.0, 5.7821430, 4.04870010]}
deputies:
  - name: deputy1
    eci: {r_km: [8005.0, -5.7357644, 8.1915204], v_kms: [0.0, 5.7785291, 4.046169666]}
  - name: deputy2
    eci: {r_km: [8000.0, -8.1915204, -5.7357644], v_kms: [4.4116832e-3, 5.7872039, 4.0414724]}
propagate: {model: truth, orbits: 5, samples: 200}
