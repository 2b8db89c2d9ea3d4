"""The two rules a name in a config follows, one for names that become folders and one for names
that become dotted paths and log topics, so that `validate` refuses what the run directory, the
``--set`` paths and the MCAP topics could not hold. A leaf module: the config schemas
(`config.schema.RunName`, `ElementName`) and the run directories (`runs.rundir`) both read it.

- A **run name** (an experiment's or network's `name`, ``--name``) is one path component: letters,
  digits, ``.``, ``_`` and ``-``, starting with a letter or digit, so never ``..``, a hidden file or
  an option; at most 100 characters.
- An **element name** (a population, assembly, projection, plasticity rule or input) is letters,
  digits, ``_``, ``+`` and ``-`` (the nuclei's assemblies are ``x+``, ``x-``…), starting with a
  letter. ``--set populations.GC.N=…``
  splits at dots and the spike topics ``/spikes/GC`` at slashes, so neither may be in a name.
"""

from __future__ import annotations

import re

__all__ = ["ELEMENT_NAME", "RUN_NAME", "name_rule"]

RUN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")
ELEMENT_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_+-]{0,63}")

_RULES = {
    RUN_NAME.pattern: "one path component of letters, digits, '.', '_' or '-', starting with a letter "
                      "or digit, at most 100 characters",
    ELEMENT_NAME.pattern: "a name of letters, digits, '_', '+' or '-', starting with a letter, at most "
                          "64 characters (no '.' or '/': names become --set paths and log topics)",
}

def name_rule(pattern: str) -> str | None:
    """What a name matching `pattern` (as pydantic reports it, anchored or not) must be, in words;
    ``None`` for a pattern that is not one of the two rules."""
    return _RULES.get(pattern.removeprefix("^").removesuffix("$"))
