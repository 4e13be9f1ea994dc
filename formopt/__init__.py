"""formopt: design and optimization of spacecraft formations.

Pipeline (one module or subpackage per stage):
constants/elements/frames -> models (CasADi) -> corrections (analytic ICs)
-> nlp (transcription, Ipopt) -> propagate/metrics (verify in truth) -> report/cli.

Units everywhere inside the package: km, s, rad. LVLH (Hill) frame of the chief:
x radial, y along-track, z orbit normal. ECI: inertial, Earth-centred.
"""
__version__ = "0.1.0"
