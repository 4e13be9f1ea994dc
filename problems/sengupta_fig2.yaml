name: sengupta_fig2
description: >
  Sengupta Fig. 2: periodic orbit at arbitrary epoch f_i = 105 deg, e = 0.3, rho0 = 10 km; the HCW state x0 = {0.5, 1.732, 0.5, 0.866, -1, 0.866} (nondimensional TH, Eq. 21 with e = 0, rho1 = rho3 = 1, alpha = beta = 30 deg). formopt correct problems/sengupta_fig2.yaml --method th gives x' = 0.762, y' = -1.331 (Eq. 20); --method sengupta adds eps * Delta, y'_1 = Delta = -2.386 (Eq. 34 corrected).
body: earth_twobody
chief:
  elements: {a_km: 10142.857143, e: 0.3, i_deg: 45.0, raan_deg: 0.0, argp_deg: 0.0, f_deg: 105.0}
deputies:
  - name: deputy
    # the printed {0.5, 1.732, 0.5, 0.866, -1, 0.866} with sqrt(3), sqrt(3)/2 unrounded
    th_state: {rho0_km: 10.0, state: [0.5, 1.7320508075688772, 0.5, 0.8660254037844386, -1.0, 0.8660254037844386]}
propagate: {model: truth, orbits: 5, samples: 200}
