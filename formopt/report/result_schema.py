"""JSON schemas (draft 2020-12) of the result.json files, one per command: the documented contract
scripts rely on (fields may be added, never renamed). ``tests/test_report.py`` validates real
outputs against them. ``python -m formopt.report.result_schema`` prints them."""
from __future__ import annotations

import json

from ..design.registry import TYPES  # the problem types (one registry)

NUM = {"type": ["number", "null"]}
VEC = lambda n: {"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n}  # noqa: E731
NULLABLE = lambda schema: {"anyOf": [schema, {"type": "null"}]}  # noqa: E731
# a failed propagation (integrator error, diverging model): every number null, with the reason
FAILURE = {"failed": {"const": True}, "error": {"type": "string"}, "reason": {"type": "string"},
           "failed_at_t_s": NUM, "failed_at_orbit": NUM}
STATUS = {"status": {"enum": ["ok", "failed"]}, "failures": {"type": "array", "items": {"type": "string"}}}


def _methods() -> list:
    from ..corrections import METHODS

    return list(METHODS)


METRICS = {
    "type": "object",
    "required": ["along_track_drift_m_per_orbit", "along_track_drift_m_per_orbit_at_periods", "final_lvlh", "lvlh_frame_rate"],
    "properties": {
        "along_track_drift_m_per_orbit": NUM, "along_track_drift_m_per_orbit_at_periods": NUM,
        "drift_index_km": NUM, "drift_index_pct": NUM, "sma_difference_m": NUM, "energy_mismatch_km2_s2": NUM,
        "final_lvlh": NULLABLE(VEC(6)), "lvlh_frame_rate": {"type": ["string", "null"]}, **FAILURE,
        "orbit_period_s": NUM, "orbit_definition": {"type": ["string", "null"]},
        "propagation_method": {"type": ["string", "null"]}, "integration_error_km": NUM,
    },
}
PROPAGATE = {
    "$schema": "https://json-schema.org/draft/2020-12/schema", "title": "formopt propagate result.json",
    "type": "object", "required": ["schema_version", "problem", "model", "orbits", "t_s", "deputies", "lvlh_frame_rate"],
    "properties": {
        "schema_version": {"type": "string"}, "problem": {"type": "string"}, "model": {"type": "string"},
        "orbits": {"type": "number"}, "samples_per_orbit": {"type": "integer"},
        "lvlh_frame_rate": {"enum": ["exact", "ginn", "model", None]},  # null: every deputy failed
        "t_s": NULLABLE({"type": "array", "items": {"type": "number"}, "minItems": 2}), **STATUS,
        "deputies": {"type": "array", "minItems": 1, "items": {
            "type": "object", "required": ["name", "lvlh", "metrics"],
            "properties": {"name": {"type": "string"}, "lvlh": NULLABLE({"type": "array", "items": VEC(6)}), "metrics": METRICS}}},
    },
}
VERIFY_ENTRY = {"type": "object", "required": ["along_track_drift_m_per_orbit", "drift_index_pct", "before"],
                "properties": {"along_track_drift_m_per_orbit": NUM, "drift_index_pct": NUM, **FAILURE,
                               "before": {"type": "object", "properties": {"along_track_drift_m_per_orbit": NUM, **FAILURE}}}}
CORRECT = {
    "$schema": "https://json-schema.org/draft/2020-12/schema", "title": "formopt correct result.json",
    "type": "object", "required": ["schema_version", "problem", "method", "model_derived_for", "at_orbits", "status", "deputies"],
    "properties": {
        "schema_version": {"type": "string"}, "problem": {"type": "string"}, "method": {"enum": _methods()}, **STATUS,
        "model_derived_for": {"type": "string"}, "at_orbits": {"type": "number"}, "verify_orbits": NUM,
        "deputies": {"type": "array", "minItems": 1, "items": {
            "type": "object", "required": ["name", "before", "after", "dv_mps", "dv_norm_mps", "predicted"],
            "not": {"anyOf": [{"required": ["dv_kms"]}, {"required": ["dv_norm"]}]},   # schema 1 keys, gone
            "properties": {"name": {"type": "string"}, "before": VEC(6), "after": VEC(6),
                           "dv_mps": dict(VEC(3), description="the impulse after - before, LVLH, m/s"),
                           "dv_norm_mps": {"type": "number", "minimum": 0, "description": "|dv|, m/s"},
                           "predicted": {"type": "object"}, "failures": {"type": "array", "items": {"type": "string"}},
                           "verify": {"type": "object", "required": ["truth"], "properties": {"truth": VERIFY_ENTRY},
                                      "additionalProperties": VERIFY_ENTRY}}}},
    },
}
TRUTH = {"type": "object", "required": ["along_track_drift_m_per_orbit", "requirement_residual"],
         "properties": {"along_track_drift_m_per_orbit": NUM, "requirement_residual": {"type": ["object", "null"]},
                        "passed": {"type": ["boolean", "null"]}, "failed": {"const": True}, "error": {"type": "string"},
                        "verified": {"const": False}}}  # verified: false (passed null) when solved with verify=False
SCHEMA_VERSION = {"type": "string", "description": "the document's version (formopt.design.results.SCHEMA_VERSION)"}
BODY_CONSTANTS = {"type": "object", "required": ["name", "mu_km3_s2", "re_km", "j2"],
                  "description": "the central body's constants (inline bodies too): what the result is re-flown with",
                  "properties": {"name": {"type": "string"}, "mu_km3_s2": {"type": "number", "exclusiveMinimum": 0},
                                 "re_km": {"type": "number", "exclusiveMinimum": 0}, "j2": {"type": "number"}}}
CHIEF = {"type": "object", "required": ["a_km", "e", "period_s"],
         "description": "the chief at the epoch: r_eci_km / v_eci_kms (repr precision) rebuild it exactly; "
                        "elements (km, rad) and periods for reading",
         "properties": {"a_km": {"type": "number"}, "e": {"type": "number"}, "period_s": {"type": "number"},
                        "orbit_period_s": {"type": "number"}, "orbit_definition": {"type": "string"},
                        "r_eci_km": VEC(3), "v_eci_kms": VEC(3),
                        "elements": {"type": "object", "required": ["a_km", "e", "i_rad", "raan_rad", "argp_rad", "f_rad"],
                                     "properties": {k: {"type": "number"} for k in
                                                    ("a_km", "e", "i_rad", "raan_rad", "argp_rad", "f_rad")}}}}
REQUIREMENT = {"type": "object", "required": ["type"],
               "description": "impulsive designs: the requirement the truth check judged (keeping: energy_match | "
                              "no_drift | box; reconfiguration)",
               "properties": {"type": {"type": "string"},
                              "tolerance_km": {"description": "box: one number (all axes: the 3-D distance) or "
                                                              "[radial, along-track, cross-track] km",
                                               "anyOf": [NUM, VEC(3)]},
                              "samples_per_orbit": {"type": ["integer", "null"]},
                              "min_rn_separation_km": NUM,
                              "from_orbits": NUM, "drift_orbits": {"type": ["integer", "null"]}}}
SOLVE = {
    "$schema": "https://json-schema.org/draft/2020-12/schema", "title": "formopt solve result.json",
    "type": "object", "required": ["type", "model", "status", "deputies", "analytical", "solver", "schema_version", "body_constants", "frame_rate"],
    "properties": {
        "schema_version": SCHEMA_VERSION, "body": {"type": "string"}, "body_constants": BODY_CONSTANTS,
        "frame_rate": {"enum": ["exact", "ginn"]},
        "chief": dict(CHIEF, required=CHIEF["required"] + ["r_eci_km", "v_eci_kms"]), "requirement": REQUIREMENT,
        "horizon_orbits": {"type": "number"}, "verify_orbits": NUM, "length_scale_km": {"type": "number"},
        "type": {"enum": list(TYPES)}, "model": {"type": "string"},
        "status": {"enum": ["ok", "failed"]},
        "deputies": {"type": "array", "minItems": 1, "items": {
            "type": "object", "required": ["name", "initial_lvlh", "impulses", "total_dv_mps", "truth"],
            "properties": {"name": {"type": "string"}, "initial_lvlh": VEC(6), "total_dv_mps": NUM, "truth": TRUTH,
                           "designed_lvlh": NULLABLE(VEC(6)), "target_lvlh": NULLABLE(VEC(6)),
                           "impulses": {"type": "array", "items": {"type": "object", "required": ["t_s", "dv_mps"],
                                                                   "properties": {"t_s": {"type": "number"}, "dv_mps": VEC(3)}}}}}},
        "analytical": {"type": "object", "required": ["method", "total_dv_mps", "truth"]},
        "solver": {"type": "object", "required": ["status", "iterations", "wall_s"],
                   "properties": {"status": {"type": "string"}, "iterations": {"type": "integer"}, "wall_s": {"type": "number"}}},
        "lower_bound": {"type": ["object", "null"]},
    },
}
CELL = {"type": ["number", "string", "boolean", "null"]}
COMPARISON = {"type": "object", "required": ["columns", "rows"],
              "description": "the analytical-vs-optimized table: a residual column holds a number in the unit its name "
                             "gives (e.g. box_max_error_km); free text only in 'note'",
              "properties": {"columns": {"type": "array", "items": {"type": "string"}, "contains": {"const": "total_dv_mps"}},
                             "rows": {"type": "array", "items": {"type": "array", "items": CELL}}}}
ANALYTICAL_METHODS = {"type": "object", "additionalProperties": {"type": "array", "items": {
    "type": "object", "required": ["method", "total_dv_mps", "truth_drift_m_per_orbit"],
    "properties": {"method": {"type": "string"}, "total_dv_mps": NUM, "truth_drift_m_per_orbit": NUM, "note": {"type": "string"}}}}}
# one document shape per command: compare writes the solve document plus the comparison at top level
COMPARE = dict(SOLVE, title="formopt compare result.json", required=SOLVE["required"] + ["comparison", "analytical_methods"],
               properties=dict(SOLVE["properties"], comparison=COMPARISON, analytical_methods=ANALYTICAL_METHODS),
               **{"not": {"required": ["result"]}})
FIGURE = {"type": "object", "required": ["stored", "recomputed", "rel_diff"],
          "properties": {"stored": {}, "recomputed": {}, "rel_diff": NUM}}
VERIFY = {
    "$schema": "https://json-schema.org/draft/2020-12/schema", "title": "formopt verify verify.json",
    "type": "object", "required": ["schema_version", "command", "problem", "type", "rtol", "agree", "max_rel_diff", "deputies"],
    "properties": {
        "schema_version": SCHEMA_VERSION, "command": {"const": "verify"}, "problem": {"type": "string"},
        "type": {"enum": list(TYPES)}, "source": {"type": ["string", "null"]}, "orbits": NUM,
        "rtol": {"type": "number"}, "agree": {"type": "boolean"}, "max_rel_diff": NUM,
        "figures": {"type": "object", "additionalProperties": FIGURE},
        "deputies": {"type": "array", "minItems": 1, "items": {
            "type": "object", "required": ["name", "kind", "agree", "passed", "figures"],
            "properties": {"name": {"type": "string"}, "kind": {"enum": ["shooting", "flight", "receding"]}, "agree": {"type": "boolean"},
                           "error": {"type": ["string", "null"]}, "stored_error": {"type": ["string", "null"]},
                           "passed": {"type": "object", "properties": {"stored": {"type": ["boolean", "null"]},
                                                                       "recomputed": {"type": ["boolean", "null"]}}},
                           "figures": {"type": "object", "additionalProperties": FIGURE}}}},
    },
}
SCHEMAS = {"propagate": PROPAGATE, "correct": CORRECT, "solve": SOLVE, "compare": COMPARE, "verify": VERIFY}

if __name__ == "__main__":  # pragma: no cover
    print(json.dumps(SCHEMAS, indent=2))
