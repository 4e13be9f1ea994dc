# Default Ipopt settings for formopt's NLPs (nlpsol 'ipopt'). Any Ipopt option may be added under ipopt.
name: solver_ipopt
expand: true          # expand MX graphs to SX: fastest for the small NLPs here
ipopt:
  tol: 1.0e-10
  acceptable_tol: 1.0e-8
  max_iter: 500
  print_level: 0
  mu_strategy: adaptive
  hessian_approximation: exact
