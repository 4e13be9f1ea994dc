# The default Ipopt settings with the NLP expanded to SX before solving: a slow build (seconds, growing
# with the steps of the horizon) and 3-7x faster Ipopt iterations (notes/engine.md). For
# build-once-solve-many use, e.g. a sweep solving hundreds of cases of one structure per worker.
name: solver_ipopt_expanded
expand: true
derivatives: casadi   # CasADi's AD of the expanded graph (not formopt.nlp.taylor's kernels)
ipopt:
  tol: 1.0e-10
  acceptable_tol: 1.0e-8
  max_iter: 500
  print_level: 0
  mu_strategy: adaptive
  hessian_approximation: exact
