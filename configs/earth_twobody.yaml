# Spherical Earth (J2 = 0): Keplerian checks and the two-body propagations of Sengupta et al.
name: earth_twobody
mu_km3_s2: 398600.4418
re_km: 6378.137
j2: 0.0
