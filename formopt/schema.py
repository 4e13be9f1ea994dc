"""The YAML problem schema as data: every field, its unit, default and allowed values.

``FIELDS`` is the single description the reference page ``docs/schema.md`` is generated from
(``python -m formopt.schema > docs/schema.md``); ``tests/test_schema.py`` checks that the page
is up to date and that the set of fields here equals the set the parsers accept (it records
every allowed-key set the validators of ``formopt.problem`` and ``formopt.design`` use). The
enums come from the code's own registries: models, corrections, problem types.
Path syntax: ``a.b`` nested key, ``a[]`` list items, ``a.<name>`` a mapping keyed by names.
"""
from __future__ import annotations

from dataclasses import dataclass

from .constants import (LIMITS, MAX_HORIZON_ORBITS, MAX_IMPULSES, MAX_ORBITS, MAX_SAMPLES_PER_ORBIT, MAX_SCP_HORIZON_ORBITS,
                        MAX_STEPS_PER_ORBIT)


def _names(kind: str) -> str:
    """The enum of a field, from the one list the code uses (models, corrections)."""
    if kind == "models":
        from .models import MODEL_NAMES

        return " | ".join(MODEL_NAMES)
    from .corrections import METHODS

    return " | ".join(METHODS)


def _design_types() -> str:
    """The ``design.type`` enum, from the problem-type registry (formopt.design.registry)."""
    from .design.registry import TYPES

    return " | ".join(TYPES)


def _warm_defaults() -> str:
    """The default warm start of every model, from the one table the code uses."""
    from .models import DEFAULT_WARM_START

    return ", ".join(f"{m}: {w}" for m, w in DEFAULT_WARM_START.items())


@dataclass(frozen=True)
class Field:
    path: str
    unit: str
    default: str
    allowed: str
    description: str


F = Field
STATE = "[3] numbers"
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
    F("design", "-", "-", "mapping", "what `formopt solve` / `compare` do (formopt/design/)"),
    F("design.type", "-", "(required)", _design_types(), "problem type (formopt/design/registry.py)"),
    F("design.description", "-", "''", "string", "free text"),
    F("design.model", "-", "truth", _names("models"), "model of the NLP"),
    F("design.warm_start", "-", "per model (measured, notes/warm_start.md): " + _warm_defaults(),
      _names("methods") + " | none", "initial guess of the NLP"),
    F("design.horizon_orbits", "chief orbits", "shooting: 1 (Keplerian) / 2 (J2); else required",
      f"> 0, <= {MAX_HORIZON_ORBITS:g} (whole for shooting); x steps_per_orbit <= MAX_NLP_STEPS; keeping on the scp "
      f"engine <= {MAX_SCP_HORIZON_ORBITS:g}, x steps_per_orbit <= MAX_SCP_STEPS", "horizon"),
    F("design.horizon_days", "days", "-", "> 0 (keeping only; not with horizon_orbits)",
      "keeping horizon in days (86400 s), converted to chief orbits (osculating period at the epoch)"),
    F("design.engine", "-", "auto", "auto | full_nlp | scp",
      "keeping: full_nlp = RK4 inside one Ipopt NLP (formopt.nlp.keeping; free times, joint deputies); scp = "
      "sequential linearization, cost linear in the horizon (formopt.nlp.keeping_scp); auto = scp for a periodic "
      "schedule, a horizon > 20 orbits, design.safety, reference nominal or size_fraction, else full_nlp"),
    F("design.safety", "-", "none", "mapping", "keeping (scp): passive safety"),
    F("design.safety.min_rn_separation_km", "km", "(required)", "> 0",
      "minimum distance from the chief in the radial / cross-track plane at every box sample (e/i-vector "
      "separation; linearized about each iterate, checked again in truth)"),
    F("design.mode", "-", "plan", "plan | receding",
      "keeping: plan = one plan over the horizon; receding = plan over receding.plan_orbits, execute "
      "receding.execute_orbits in truth with execution errors, navigate, replan, to the horizon (formopt.design.receding)"),
    F("design.receding", "-", "(required with mode receding)", "mapping", "keeping, mode receding: the closed loop and its "
      "Monte Carlo runs (on the sweep executors: `formopt solve --workers N`, `--scheduler`)"),
    F("design.receding.plan_orbits", "chief orbits", "(required)", ">= 2 impulse intervals of a periodic schedule",
      "length of each plan (the scp engine over the schedule's impulses in the window)"),
    F("design.receding.execute_orbits", "chief orbits", "(required)", "> 0, <= plan_orbits",
      "part of each plan executed before replanning"),
    F("design.receding.runs", "-", "1", "integer in [1, 10000]", "Monte Carlo runs (one when every error is zero)"),
    F("design.receding.seed", "-", "0", "integer >= 0", "run r of deputy d draws from numpy default_rng([seed, r, d])"),
    F("design.receding.violation_cost_mps_per_m", "m/s per m", "1", "> 0",
      "the soft box: Δv a plan may spend per metre of box violation per sample (an exact penalty above the box "
      "multipliers: with zero errors the plans are the hard box's)"),
    F("design.receding.errors", "-", "all 0", "mapping", "1-sigma Gaussian errors (formopt.design.closed_loop)"),
    F("design.receding.errors.maneuver_magnitude_pct", "%", "0", ">= 0, < 100", "|dv| scaled by 1 + N(0, pct/100)"),
    F("design.receding.errors.maneuver_pointing_deg", "deg", "0", ">= 0, <= 90",
      "dv direction tilted by a 2-D Gaussian of this sigma per transverse axis"),
    F("design.receding.errors.nav_position_m", "m", "0", ">= 0",
      "estimated LVLH position error per axis, drawn at every replanning"),
    F("design.receding.errors.nav_velocity_mmps", "mm/s", "0", ">= 0",
      "estimated LVLH velocity error per axis, drawn at every replanning"),
    F("design.solver", "-", "solver_ipopt", "configs/solver_*.yaml name, a path (relative: to the problem file's folder) "
      "or a mapping {name, options}", "Ipopt settings"),
    F("design.solver.name", "-", "solver_ipopt", "as design.solver", "the solver config the options override"),
    F("design.solver.options", "-", "{}", "mapping of Ipopt options (name: number or string)",
      "Ipopt options over the config's ipopt block"),
    F("design.free", "-", "[vx, vy, vz]", "list from x, y, z, vx, vy, vz", "shooting: components of the initial state to change"),
    F("design.objective", "-", "geometry", "geometry | insertion_dv", "shooting objective"),
    F("design.weights", "-", "1 (scaled)", "[6] positive numbers", "shooting geometry-objective weights"),
    F("design.secular", "-", "[along_track]", "list from along_track, radial, cross_track", "J2 shooting: secular terms zeroed"),
    F("design.closure", "-", "along_track", "along_track | full", "Keplerian shooting closure"),
    F("design.transcription", "-", "single", "single | multiple", "shooting transcription"),
    F("design.integrator", "-", "rk4", "rk4 | cvodes", "single-shooting integrator"),
    F("design.nodes_per_orbit", "-", "1", "integer dividing steps_per_orbit", "multiple shooting nodes"),
    F("design.steps_per_orbit", "-", "per model", f"integer in [8, {MAX_STEPS_PER_ORBIT}]", "RK4 steps per orbit inside the NLP"),
    F("design.impulses", "-", "(required for keeping / reconfiguration)", "mapping", "impulse plan"),
    F("design.impulses.count", "-", "(required)", f"integer in [1, {MAX_IMPULSES}]", "number of impulses"),
    F("design.impulses.times_orbits", "chief orbits", "-", "[count] non-decreasing numbers in [0, horizon]", "fixed times"),
    F("design.impulses.free_times", "-", "false", "bool", "times are decision variables"),
    F("design.impulses.window_orbits", "chief orbits", "[0, horizon]", "[t_min, t_max]", "free-time window"),
    F("design.impulses.min_gap_orbits", "chief orbits", "0", ">= 0", "minimum spacing of free times"),
    F("design.impulses.every_orbits", "chief orbits", "-", "> 0 (fractions allowed: 0.5 = two phases per orbit); not "
      "with count / times_orbits / free_times", "periodic schedule: impulses at offset, offset + every, ... < horizon"),
    F("design.impulses.offset_orbits", "chief orbits", "0", ">= 0, < horizon", "time of the first periodic impulse"),
    F("design.impulses.unit", "-", "osculating", "osculating | draconitic",
      "orbit of every_orbits / offset_orbits: the osculating period at the epoch, or the chief's mean "
      "argument-of-latitude period in J2 truth (burns that keep their argument of latitude over the mission)"),
    F("design.requirement", "-", "(required for keeping)", "mapping", "keeping requirement"),
    F("design.requirement.type", "-", "(required)", "energy_match | no_drift | box", "requirement type"),
    F("design.requirement.tolerance_km", "km", "(required for box, or size_fraction)",
      "> 0, or a mapping {radial, along_track, cross_track}",
      "box half-size: a number bounds the 3-D distance |r - r_ref|, the mapping each LVLH axis. A per-axis box "
      "needs at least two manoeuvre phases per orbit: an impulse leaves the radial and cross-track position at its "
      "own phase one orbit later unchanged, and J2 moves the radial position ~1 m per orbit in LEO (refused with "
      "every_orbits a whole number); two phases half an orbit apart leave the cross-track position at those phases "
      "unchanged too (sin(n T/2) = 0): put them away from the nodes when J2 drifts the node (an inclination "
      "difference near polar orbits)"),
    F("design.requirement.tolerance_km.radial", "km", "(required)", "> 0", "radial (x) half-size"),
    F("design.requirement.tolerance_km.along_track", "km", "(required)", "> 0", "along-track (y) half-size"),
    F("design.requirement.tolerance_km.cross_track", "km", "(required)", "> 0", "cross-track (z) half-size"),
    F("design.requirement.size_fraction", "-", "-", "(0, 1], not with tolerance_km (scp engine)",
      "per-axis half-size = this fraction of each deputy's size (largest |r_ref| over the reference's first orbit)"),
    F("design.requirement.reference", "-", "target if given, else the given state corrected by the warm start",
      "nominal | given | target",
      "box reference: nominal = the deputy's geometry as its periodic curve (HCW-given deputies: the periodic part "
      "of Ginn Eq. 4.15 through the given state at the chief's mean argument-of-latitude rate in truth; th_geometry: "
      "the periodic TH orbit at the chief's anomalistic mean motion); given / target = that state coasting"),
    F("design.requirement.samples_per_orbit", "per orbit", "20", "integer >= 1", "box sampling"),
    F("design.requirement.from_orbits", "chief orbits", "last impulse (every_orbits: the first)", "0..horizon",
      "box holds from this time"),
    F("design.requirement.drift_orbits", "chief orbits", "2", "integer >= 2", "no_drift: orbits of the drift estimate"),
    F("design.target", "-", "-", "mapping", "reconfiguration / box: target relative orbit at the epoch (one deputy)"),
    F("design.target.lvlh", "-", "-", "mapping", "LVLH state"),
    F("design.target.lvlh.r_km", "km", "(required)", STATE, "position"),
    F("design.target.lvlh.v_kms", "km/s", "(required)", STATE, "velocity"),
    F("design.targets", "-", "-", "mapping deputy name -> {lvlh}", "per-deputy targets"),
    F("design.targets.<name>.lvlh", "-", "-", "mapping", "LVLH state"),
    F("design.targets.<name>.lvlh.r_km", "km", "(required)", STATE, "position"),
    F("design.targets.<name>.lvlh.v_kms", "km/s", "(required)", STATE, "velocity"),
    F("design.max_dv_mps", "m/s", "none", "> 0", "per-impulse bound"),
    F("design.epigraph", "-", "sqrt", "sqrt | square", "smooth form of the impulse norms"),
    F("design.joint", "-", "false", "bool", "solve all deputies in one NLP"),
    F("design.min_separation_km", "km", "none", ">= 0", "joint: minimum distance between every pair at sampled times"),
    F("design.separation_samples_per_orbit", "per orbit", "20", "integer >= 1", "separation sampling"),
    F("design.length_km", "km", "formation size", "> 0", "scale of the NLP variables and tolerances"),
    F("design.verify_orbits", "chief orbits", "max(10, horizon)", f">= 2, <= {MAX_ORBITS:g}", "shooting: truth re-propagation span"),
    F("design.truth_check", "-", "-", "mapping", "pass criteria of the truth verification"),
    F("design.truth_check.drift_m_per_orbit", "m/orbit", "0.1 x L[km]", "> 0", "allowed secular drift"),
    F("design.truth_check.position_km", "km", "1e-3 x L", "> 0", "allowed closure / target position error"),
    F("design.compare_warm_start", "-", "true", "bool", "shooting: also solve from the given (uncorrected) state"),
)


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
