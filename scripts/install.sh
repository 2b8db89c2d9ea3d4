#!/usr/bin/env bash
# Install neurocb and what it needs on a Debian/Ubuntu machine: the system libraries MuJoCo's
# headless (EGL) renderer loads, then the package itself with its test extra.
#
# Where it installs: into the virtual environment that is active when the script runs
# ($VIRTUAL_ENV); otherwise into the project's own .venv/ (made here, once, from $PYTHON or the
# first python3 on PATH), so that nothing is installed into a system Python (which Debian and
# Ubuntu mark externally managed, PEP 668). Afterwards .venv/bin/neurocb and .venv/bin/python
# work from any shell, activated or not.
#
#   NEUROCB_EXTRAS       the extras to install (default: test; CI adds nwb, neo, and spark where Java exists)
#   NEUROCB_WHEEL_EXTRAS extras added only where their packages install from wheels for this Python
#                        (CI: nest, whose NEST simulator has no sdist worth building here)
set -euo pipefail
cd "$(dirname "$0")/.."

extras="${NEUROCB_EXTRAS:-test}"
wheel_extras="${NEUROCB_WHEEL_EXTRAS:-}"
base=""

if [ -n "${VIRTUAL_ENV:-}" ]; then
  py="$VIRTUAL_ENV/bin/python"
  echo "installing into the active virtual environment $VIRTUAL_ENV"
else
  base="${PYTHON:-$(command -v python3 || true)}"
  if [ -z "$base" ]; then
    echo "error: no python3 on PATH; install Python >= 3.10 (apt-get install python3) or set PYTHON=/path/to/python3" >&2
    exit 1
  fi
  py=".venv/bin/python"
fi
# A .venv/ left without pip (a venv made before python3.X-venv was installed) is made again.
make_venv=""
if [ -z "${VIRTUAL_ENV:-}" ] && ! "$py" -m pip --version >/dev/null 2>&1; then
  make_venv=1
fi

DEBIAN_PACKAGES=(libegl1 libgl1-mesa-dri libopengl0)
# Debian splits venv's pip bootstrap (ensurepip) out of its python3 into python3.X-venv.
if [ -n "$make_venv" ] && ! "$base" -c 'import ensurepip' >/dev/null 2>&1; then
  DEBIAN_PACKAGES+=("$("$base" -c 'import sys; print("python%d.%d-venv" % sys.version_info[:2])')")
fi

if command -v dpkg >/dev/null 2>&1; then
  missing=()
  for pkg in "${DEBIAN_PACKAGES[@]}"; do
    dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
    echo "installing Debian packages: ${missing[*]}"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
else
  echo "not a Debian system: install EGL + Mesa (libEGL, libGL DRI drivers, libOpenGL) yourself" >&2
fi

if [ -n "$make_venv" ]; then
  "$base" -c 'import sys; sys.exit(sys.version_info < (3, 10))' || {
    echo "error: $base is Python $("$base" -c 'import platform; print(platform.python_version())'); neurocb needs >= 3.10 (set PYTHON=...)" >&2
    exit 1
  }
  echo "creating the project's virtual environment .venv/ with $base"
  "$base" -m venv --clear .venv
fi

"$py" -m pip install -q --disable-pip-version-check -e ".[$extras]"
for extra in ${wheel_extras//,/ }; do
  "$py" -m pip install -q --disable-pip-version-check --only-binary=nest-simulator,pyNN -e ".[$extras,$extra]" \
    >/dev/null 2>&1 || echo "no wheels of extra $extra for this Python: the tests that need it skip"
done
echo "installed: $("$py" -c 'import sys; print(sys.prefix)')/bin/neurocb"
