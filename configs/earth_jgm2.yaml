# Earth, JGM-2 zonal J2 as used by Ginn (2006). The default body of every problem.
name: earth_jgm2
mu_km3_s2: 398600.4418
re_km: 6378.137
j2: 1.082626925638815e-3
