"""The MuJoCo scenes a robot config can name, and the names each defines, read from the MJCF
text without compiling it, so that `neurocb validate` can check a config's camera, joints and
tracked object where they are written (no MuJoCo import, no renderer).
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from pathlib import Path

SCENE_DIR = Path(__file__).resolve().parents[1] / "robot" / "assets" / "ur3"
"""Where the scenes live: ``scene_<name>.xml``, each including the arm (``ur3.xml``)."""

_KINDS = {"camera": "camera", "site": "site", "joint": "joint", "flex": "flex", "flexcomp": "flex"}


@functools.lru_cache(maxsize=None)
def scene_names(scene: str) -> dict[str, frozenset[str]]:
    """Names of the cameras, sites, joints and flexes (a ``flexcomp`` makes a flex of its name)
    that ``scene_<scene>.xml`` and the files it includes define."""
    found: dict[str, set[str]] = {kind: set() for kind in set(_KINDS.values())}
    _collect(SCENE_DIR / f"scene_{scene}.xml", found)
    return {kind: frozenset(names) for kind, names in found.items()}


def _collect(path: Path, found: dict[str, set[str]]) -> None:
    for element in ET.parse(path).getroot().iter():
        if element.tag == "include":
            _collect(path.parent / element.attrib["file"], found)
        elif element.tag in _KINDS and "name" in element.attrib:
            found[_KINDS[element.tag]].add(element.attrib["name"])
