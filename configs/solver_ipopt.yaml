# Default Ipopt settings for formopt's NLPs (nlpsol 'ipopt'). Any Ipopt option may be added under ipopt.
name: solver_ipopt
expand: auto          # false in a command (the MX graph of segment calls builds 4-12x faster, iterates
                      # 3-7x slower: 0.2-0.3x the total of expanding), true in a sweep worker with many
                      # cases (formopt.nlp.ipopt.expect_many_solves; notes/engine.md)
derivatives: auto     # exact derivatives of shooting NLPs from compiled forward sensitivities of the RK4 step
                      # (formopt.nlp.taylor) where a C compiler is there; casadi: CasADi's own AD (notes/engine.md)
ipopt:
  tol: 1.0e-10
  acceptable_tol: 1.0e-8
  max_iter: 500
  print_level: 0
  mu_strategy: adaptive
  hessian_approximation: exact
