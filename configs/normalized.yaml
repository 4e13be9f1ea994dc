# Canonical units of the book chapter's examples: distances in a0, time in sqrt(a0^3/mu), mu = 1.
# re is only used for the perigee-above-surface check; J2 = 0 (Keplerian).
name: normalized
mu_km3_s2: 1.0
re_km: 0.5
j2: 0.0
