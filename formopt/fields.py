"""One row of the problem-file schema: a field's path, unit, default, allowed values and meaning.

Declared beside the code that parses the field (the common design fields in
:mod:`formopt.design.spec`, each problem type's own in its module's ``SCHEMA``); :mod:`formopt.schema`
collects them into ``FIELDS`` and renders docs/schema.md. Path syntax: ``a.b`` nested key,
``a[]`` list items, ``a.<name>`` a mapping keyed by names.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Field:
    path: str
    unit: str
    default: str
    allowed: str
    description: str


F = Field
STATE = "[3] numbers"  # the allowed value of a 3-vector field

__all__ = ["Field", "F", "STATE"]
