"""The `neurocb` console script the tests start as a user would: the one installed beside the
running interpreter (`.venv/bin/neurocb` when the suite runs as `.venv/bin/python -m pytest`,
activated or not), else the one on PATH; None where neither exists."""

import os
import shutil
import sys

NEUROCB = shutil.which("neurocb", path=os.path.dirname(sys.executable)) or shutil.which("neurocb")
