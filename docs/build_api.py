"""Build formopt's API reference (HTML) from the docstrings with pdoc.

    python docs/build_api.py [OUT_DIR] [--no-source]   # default docs/api/ (not committed); open OUT_DIR/index.html

pdoc comes with the ``docs`` extra (``pip install -e ".[docs]"``, also in ``test``). The reference
covers the public modules of :data:`PUBLIC_MODULES` and nothing else: the package's lazy top-level
names (``formopt.Chief``, ``formopt.solve``, ``formopt.verify``, ...) are documented where they are
defined (:mod:`formopt.api`, :mod:`formopt.refly`); a module with ``__all__`` shows exactly those
names, one without it the public names it defines. ``tests/test_apidoc.py`` builds it and
``tests/test_docstrings.py`` checks that every public name of these modules has a docstring.
"""
from __future__ import annotations

import argparse
import re
import sys
import warnings
from pathlib import Path

DOCS = Path(__file__).resolve().parent
DEFAULT_OUT = DOCS / "api"

# The public modules: what a script is meant to import. Left out on purpose: formopt.cli (the
# command line; `formopt --help`), formopt.schema (rendered as docs/schema.md), the internals
# (cache, jit, multistep, progress, reference: the heyoka test oracle) and the subpackages'
# implementation modules (models.*, corrections.*, design.*, nlp, report, sweep.*), whose public
# names are re-exported by their package.
PUBLIC_MODULES = (
    "formopt",
    "formopt.api",            # typed problem objects and calls (Chief, Deputy, Problem, solve, ...)
    "formopt.refly",          # formopt.verify(result.json): a result flown again in truth
    "formopt.results",        # SCHEMA_VERSION, dv_text, ResultDocument (typed result documents)
    "formopt.problem",        # YAML problem files -> parsed problems
    "formopt.constants",      # central bodies (mu, Re, J2), limits
    "formopt.limits",         # ConfigError and the file-reading limits
    "formopt.elements",       # orbital elements <-> ECI, Kepler's equation, the Chief
    "formopt.meanelements",   # first-order J2 mean <-> osculating elements, secular rates
    "formopt.roe",            # relative orbital elements (D'Amico), osculating or mean
    "formopt.frames",         # ECI <-> LVLH, J2 acceleration, TH scaling
    "formopt.models",         # relative-dynamics models (CasADi), get_model
    "formopt.corrections",    # analytical initial-condition corrections, apply
    "formopt.design",         # design problems: parse, solve_problem, results
    "formopt.propagate",      # propagation of any model
    "formopt.trajectory",     # Trajectory, what every propagator returns
    "formopt.fastprop",       # compiled truth propagator, propagate_truth / propagate_batch
    "formopt.flight",         # a deputy flown with impulses
    "formopt.truth_check",    # metrics and re-propagation in truth
    "formopt.metrics",        # drift, drift index, errors
    "formopt.periods",        # the orbit unit (anomalistic / osculating period)
    "formopt.lowerbound",     # closed-form dv lower bounds
    "formopt.keeping_bound",  # dv per unit time to hold a box against J2's nodal drift
    "formopt.tasks",          # propagate / correct / solve / compare as library calls
    "formopt.sweep",          # sweeps: load_sweep, run_sweep
    "formopt.io",             # bounded YAML reader, atomic output, JSON
)


def pdoc_specs(modules=PUBLIC_MODULES) -> list[str]:
    """pdoc module specifications for exactly ``modules``: the package (pdoc walks every
    submodule) followed by an exclusion pattern for every module not listed."""
    keep = "|".join(re.escape(m) for m in modules)
    return ["formopt", f"!(?!(?:{keep})$)"]


def build(out_dir=DEFAULT_OUT, modules=PUBLIC_MODULES, show_source: bool = True) -> list[Path]:
    """Write the HTML reference of ``modules`` into ``out_dir`` (created); returns the module pages
    written (one ``.html`` per module; pdoc adds ``index.html`` and ``search.js``). ``show_source``:
    each object's source, highlighted (two thirds of the build time)."""
    try:
        import pdoc
        import pdoc.render
    except ImportError as exc:
        raise SystemExit(f"build_api: pdoc is not installed ({exc}); pip install -e \".[docs]\"") from None
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    pdoc.render.configure(docformat="restructuredtext", show_source=show_source, search=True,
                          footer_text="formopt API reference (pdoc, from the docstrings)")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pdoc.pdoc(*pdoc_specs(modules), output_directory=out)
    for w in caught:  # pdoc warns about unresolvable annotations etc.: shown, never fatal
        print(f"pdoc: {str(w.message).splitlines()[0]}", file=sys.stderr)
    pages = [out / (m.replace(".", "/") + ".html") for m in modules]
    missing = [str(p) for p in pages if not p.is_file()]
    if missing:
        raise SystemExit(f"build_api: pdoc wrote no page for {', '.join(missing)}")
    return pages


def main(argv=None) -> int:
    """Command line: ``python docs/build_api.py [OUT_DIR]``; exit 0 when every page was written."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default=str(DEFAULT_OUT), help=f"output folder (default {DEFAULT_OUT})")
    ap.add_argument("--no-source", action="store_true", help="leave out each object's source (faster)")
    args = ap.parse_args(argv)
    try:
        pages = build(args.out, show_source=not args.no_source)
    except OSError as exc:
        print(f"build_api: {exc}", file=sys.stderr)
        return 1
    print(f"API reference: {len(pages)} modules in {Path(args.out) / 'index.html'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
