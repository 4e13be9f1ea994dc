"""The input error and the file-reading limits the bounded YAML reader needs.

Below both :mod:`formopt.constants` (which lists every limit in ``LIMITS`` and re-exports these)
and :mod:`formopt.io` (which enforces them), so neither imports the other at module level.
"""
from __future__ import annotations


class ConfigError(ValueError):
    """A configuration or problem file is malformed; the message names the field."""


MAX_FILE_BYTES = 1_000_000        # a problem, sweep or config YAML file
MAX_YAML_DEPTH = 40               # nesting levels of mappings / lists in one YAML file
MAX_YAML_NODES = 200_000          # scalars + collections after alias expansion (alias bombs)
MAX_MESSAGE_CHARS = 300           # an error message is cut to this many characters (one line)

__all__ = ["ConfigError", "MAX_FILE_BYTES", "MAX_YAML_DEPTH", "MAX_YAML_NODES", "MAX_MESSAGE_CHARS"]
