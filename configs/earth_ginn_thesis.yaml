# The gravitational parameter implied by the digits printed in Ginn (2006): |V_c| of Eq. 3.34
# and n of Example 4 (see shared ERRATA). Use only to reproduce the thesis' printed numbers.
name: earth_ginn_thesis
mu_km3_s2: 398601.2
re_km: 6378.137
j2: 1.082626925638815e-3
