# The default Ipopt settings with the NLP's exact derivative Functions (gradient, constraint Jacobian,
# Hessian of the Lagrangian) compiled to C and kept on disk ($FORMOPT_CACHE_DIR, formopt cache info|clear).
# The first process of a structure builds the uncompiled solver and compiles in the background (truth
# shooting: 20-35 s of gcc -O0); later processes load the library: build 0.15-0.3 s, Ipopt 2-3x faster
# than the uncompiled MX solver, 2-3x slower than the expanded one (notes/engine.md, "Compiled shooting NLP").
name: solver_ipopt_compiled
expand: auto          # a sweep worker (many solves) expands to SX instead: 2-3x faster per case than
                      # compiled, and then nothing is compiled; a command keeps the MX graph and compiles
compile: background   # or blocking: compile on a miss in this process (a slow first build)
derivatives: casadi   # CasADi's derivative Functions, compiled (not formopt.nlp.taylor's kernels)
ipopt:
  tol: 1.0e-10
  acceptable_tol: 1.0e-8
  max_iter: 500
  print_level: 0
  mu_strategy: adaptive
  hessian_approximation: exact
