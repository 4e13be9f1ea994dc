"""The YAML problem schema as data: every field, its unit, default and allowed values.

``FIELDS`` is the single description the reference page ``docs/schema.md`` is generated from
(``python -m formopt.schema > docs/schema.md``): the problem's own fields here, the ``design``
section's declared beside their parsers (:func:`formopt.design.spec.design_fields`: the common
rows of ``formopt.design.spec.SCHEMA``, then each registered problem type's module ``SCHEMA``,
so a new type's fields reach the schema and the page from its own module); ``tests/test_schema.py`` checks that the page
is up to date and that the set of fields here equals the set the parsers accept (it records
every allowed-key set the validators of ``formopt.problem`` and ``formopt.design`` use). The
enums come from the code's own registries: models, corrections, problem types.
Path syntax: ``a.b`` nested key, ``a[]`` list items, ``a.<name>`` a mapping keyed by names.
"""
from __future__ import annotations

from .constants import LIMITS, MAX_ORBITS, MAX_SAMPLES_PER_ORBIT
from .fields import STATE, F, Field


def _names(kind: str) -> str:
    """The enum of a field, from the one list the code uses (the model registry)."""
    from .models import MODEL_NAMES

    return " | ".join(MODEL_NAMES)


def _design_fields() -> tuple:
    """The design section's rows, declared beside their parsers (formopt.design.spec.design_fields:
    the common fields, then every registered problem type's own)."""
    from .design.spec import design_fields

    return design_fields()


FIELDS: tuple[Field, ...] = (
    F("name", "-", "(required)", "non-empty string", "problem name, used in outputs"),
    F("description", "-", "''", "string", "free text shown by `formopt list` and in summary.md"),
    F("body", "-", "earth_jgm2", "config name in configs/, or a mapping", "central body"),
    F("body.name", "-", "inline", "string", "label of an inline body"),
    F("body.mu_km3_s2", "km^3/s^2", "(required inline)", "> 0", "gravitational parameter"),
    F("body.re_km", "km", "(required inline)", "> 0", "equatorial radius (J2 and the perigee check)"),
    F("body.j2", "-", "(required inline)", "number", "second zonal harmonic"),
    F("chief", "-", "(required)", "exactly one of eci, elements", "chief state at the epoch (osculating)"),
    F("chief.eci", "-", "-", "mapping", "ECI state"),
    F("chief.eci.r_km", "km", "(required)", STATE, "ECI position"),
    F("chief.eci.v_kms", "km/s", "(required)", STATE, "ECI velocity"),
    F("chief.elements", "-", "-", "mapping", "classical osculating elements; 0 <= e < 1, perigee above re"),
    F("chief.elements.a_km", "km", "(required unless rp_km)", "> 0", "semi-major axis"),
    F("chief.elements.rp_km", "km", "(instead of a_km)", "> 0", "periapsis radius; a = rp / (1 - e)"),
    F("chief.elements.e", "-", "(required)", "0 <= e < 1", "eccentricity"),
    F("chief.elements.i_deg", "deg", "(required)", "0..180", "inclination"),
    F("chief.elements.raan_deg", "deg", "0", "number", "right ascension of the ascending node"),
    F("chief.elements.argp_deg", "deg", "0", "number", "argument of periapsis"),
    F("chief.elements.f_deg", "deg", "-", "number; exactly one of f_deg, E_deg, M_deg", "true anomaly"),
    F("chief.elements.E_deg", "deg", "-", "number", "eccentric anomaly (instead of f_deg)"),
    F("chief.elements.M_deg", "deg", "-", "number", "mean anomaly (instead of f_deg)"),
    F("deputies", "-", "(required)", "non-empty list", "the deputies; each in exactly one of the forms below"),
    F("deputies[].name", "-", "deputy<k>", "unique string", "deputy name"),
    F("deputies[].eci", "-", "-", "mapping", "ECI state at the epoch"),
    F("deputies[].eci.r_km", "km", "(required)", STATE, "ECI position"),
    F("deputies[].eci.v_kms", "km/s", "(required)", STATE, "ECI velocity"),
    F("deputies[].lvlh", "-", "-", "mapping", "state in the chief LVLH frame (x radial, y along-track, z normal)"),
    F("deputies[].lvlh.r_km", "km", "(required)", STATE, "relative position"),
    F("deputies[].lvlh.v_kms", "km/s", "(required)", STATE, "relative velocity (rotating frame)"),
    F("deputies[].hcw_geometry", "-", "-", "mapping", "HCW integration constants at t = 0 (Ginn Eq. 4.15)"),
    F("deputies[].hcw_geometry.A_km", "km", "(required)", ">= 0", "in-plane amplitude"),
    F("deputies[].hcw_geometry.alpha_deg", "deg", "(required)", "number", "in-plane phase"),
    F("deputies[].hcw_geometry.B_km", "km", "(required)", ">= 0", "cross-track amplitude"),
    F("deputies[].hcw_geometry.beta_deg", "deg", "(required)", "number", "cross-track phase"),
    F("deputies[].hcw_geometry.x_off_km", "km", "0", "number", "radial offset (drifts -3/2 n x_off)"),
    F("deputies[].hcw_geometry.y_off_km", "km", "0", "number", "along-track offset"),
    F("deputies[].projected_circular", "-", "-", "mapping", "circle of radius rho in the y-z plane: B = 2A, beta = alpha"),
    F("deputies[].projected_circular.rho_km", "km", "(required)", ">= 0", "radius"),
    F("deputies[].projected_circular.alpha_deg", "deg", "0", "number", "phase"),
    F("deputies[].general_circular", "-", "-", "mapping", "circle of radius rho in 3-D: A = rho/2, B = sqrt(3) rho/2"),
    F("deputies[].general_circular.rho_km", "km", "(required)", ">= 0", "radius"),
    F("deputies[].general_circular.alpha_deg", "deg", "0", "number", "phase"),
    F("deputies[].th_geometry", "-", "-", "mapping", "periodic Tschauner-Hempel orbit (Sengupta Eq. 21) at the chief's f"),
    F("deputies[].th_geometry.rho0_km", "km", "(required)", "> 0", "scale rho0 of Sengupta Eq. 9-10"),
    F("deputies[].th_geometry.rho1", "rho0", "0", "number", "in-plane size"),
    F("deputies[].th_geometry.rho2", "rho0", "0", "number", "along-track bias"),
    F("deputies[].th_geometry.rho3", "rho0", "0", "number", "cross-track size"),
    F("deputies[].th_geometry.alpha_deg", "deg", "0", "number", "in-plane phase"),
    F("deputies[].th_geometry.beta_deg", "deg", "0", "number", "cross-track phase"),
    F("deputies[].th_state", "-", "-", "mapping", "nondimensional TH state at the chief's f (Sengupta Eq. 10-11)"),
    F("deputies[].th_state.rho0_km", "km", "(required)", "> 0", "scale rho0"),
    F("deputies[].th_state.state", "rho0, rho0/rad", "(required)", "[6] numbers", "[x, y, z, x', y', z'], ' = d/df"),
    F("deputies[].offset", "-", "-", "mapping; with any form above",
      "injection error added to the deputy's LVLH state at the epoch"),
    F("deputies[].offset.dr_km", "km", "[0, 0, 0]", STATE, "LVLH position offset"),
    F("deputies[].offset.dv_mps", "m/s", "[0, 0, 0]", STATE, "LVLH velocity offset"),
    F("frame_rate", "-", "exact", "exact | ginn", "LVLH frame rate of every ECI <-> LVLH map (README, Conventions)"),
    F("propagate", "-", "{model: truth, orbits: 5, samples: 200}", "mapping", "what `formopt propagate` does"),
    F("propagate.model", "-", "truth", _names("models"), "model"),
    F("propagate.orbits", "chief orbits", "5", f"> 0, <= {MAX_ORBITS:g}; orbits x samples <= MAX_SAMPLES_TOTAL", "span"),
    F("propagate.samples", "per orbit", "200", f"integer in [4, {MAX_SAMPLES_PER_ORBIT}]", "output samples per chief orbit"),
    F("correct", "-", "-", "mapping", "reserved for per-problem correction settings (kept as given)"),
    F("report", "-", "-", "mapping", "reserved for report settings (kept as given)"),
) + _design_fields()


# sweep files (formopt sweep; parsed by formopt.sweep.spec)
SWEEP_FIELDS: tuple[Field, ...] = (
    F("name", "-", "(required)", "non-empty string", "sweep name; default output folder out/sweeps/<name>"),
    F("description", "-", "''", "string", "free text (formopt list, summary.json)"),
    F("base", "-", "(one of base, problem)", "path", "problem file every case starts from, relative to the sweep file"),
    F("problem", "-", "(one of base, problem)", "mapping", "the base problem inline"),
    F("set", "-", "{}", "mapping path: value", "fixed overrides of the base (applied first)"),
    F("grid", "-", "{} (grid or monte_carlo)", "mapping path: [values]", "Cartesian product of the axes, last axis fastest"),
    F("monte_carlo", "-", "none", "mapping", "random draws (per grid point)"),
    F("monte_carlo.n", "-", "(required)", "integer >= 1", "draws"),
    F("monte_carlo.seed", "-", "0", "integer >= 0", "draw j uses numpy default_rng([seed, j])"),
    F("monte_carlo.perturb", "-", "(required)", "mapping path: {normal: sd} | {uniform: [lo, hi]}",
      "added to the value at the path, in the field's unit"),
    F("task", "-", "(required)", "propagate | correct | solve | compare", "what each case runs (formopt.tasks.run_task)"),
    F("options", "-", "{}", "mapping", "the command's options: propagate {model, orbits, samples, method (fast: batched), "
      "reference}; correct {method, verify_orbits, solve_for, at_orbits, mean_orbit_term, verify_models}"),
    F("metrics", "-", "the task's headline numbers", "mapping column: path", "paths into the task's result document"),
    F("plots", "-", "every metric vs the first axis", "list", "figures written to the output folder"),
    F("plots[].x", "-", "(required)", "a swept path or metric", "abscissa (x = y: histogram)"),
    F("plots[].y", "-", "(required)", "a metric", "ordinate"),
    F("plots[].series", "-", "none", "a swept path", "one line per value"),
    F("plots[].logx", "-", "false", "bool", "log abscissa"),
    F("plots[].logy", "-", "false", "bool", "log ordinate"),
    F("plots[].title", "-", "auto", "string", "figure title"),
    F("plots[].hline", "-", "none", "number", "horizontal reference line"),
)


def children() -> dict[str, set]:
    """Parent path -> set of child keys, from FIELDS."""
    out: dict[str, set] = {}
    for f in FIELDS:
        parent, _, key = f.path.rpartition(".")
        if "[]" in key:
            parent, key = key.split("[]")[0], None
        if key is None:
            continue
        out.setdefault(parent, set()).add(key)
    return out


def markdown() -> str:
    lines = ["# formopt problem file reference", "",
             "Generated from `formopt/schema.py` (`python -m formopt.schema > docs/schema.md`); "
             "`tests/test_schema.py` fails when this page, the schema and the parsers disagree.", "",
             "Units are in the field names (km, km/s, deg, m/s, orbits = chief osculating periods at the epoch). "
             "`a[]` is an item of the list `a`; `<name>` is a deputy name.", ""]
    lines += _table(FIELDS)
    lines += ["", "## Sweep files (`formopt sweep`)", "",
              "Paths are this page's field names with `[k]` list indices (e.g. `deputies[0].th_geometry.rho0_km`); "
              "quote them inside a YAML flow mapping. Examples: `problems/sweeps/`.", ""]
    lines += _table(SWEEP_FIELDS)
    lines += ["", "## What every command refuses (exit code 2, one line naming the field)", "",
              "Problem, sweep and config files are read by one loader (`formopt.io.load_yaml`) and every value is "
              "checked before any work, by `formopt validate` and by every command and flag: NaN and inf in any number; "
              "unknown names in enum-like fields (models, methods, warm starts, solvers, bodies, frame rates); wrong types; "
              "duplicate mapping keys (naming the key and its path); recursive YAML aliases; files that are missing, "
              "unreadable, binary or not UTF-8; physically impossible states (e >= 1, perigee at or below the surface, "
              "r = 0, mu <= 0); an `--out` that is an existing file, lies below a file or cannot be written; and "
              "sizes past the limits below (`formopt/constants.py`). Messages are one line, values cut.", "",
              "| limit | value | what |", "|---|---|---|"]
    lines += [f"| `{k}` | {v if isinstance(v, int) else format(v, 'g')} | {what} |" for k, (v, what) in LIMITS.items()]
    lines += ["", "A model that diverges or an integrator that fails during a run is reported, not raised: one line "
              "(`model ss2, deputy d1: integration failed at t = 1234 s (orbit 0.23): CV_TOO_MUCH_WORK`), the affected "
              "metrics null with `failed`, `error`, `reason`, `failed_at_t_s` in result.json, exit code 1."]
    return "\n".join(lines) + "\n"


def _table(fields: tuple[Field, ...]) -> list[str]:
    rows = ["| field | unit | default | allowed | description |", "|---|---|---|---|---|"]
    return rows + [f"| `{f.path}` | {f.unit} | {f.default} | {f.allowed} | {f.description} |" for f in fields]


if __name__ == "__main__":  # pragma: no cover
    print(markdown(), end="")
