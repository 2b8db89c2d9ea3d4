#!/usr/bin/env bash
# Install neurocb and what it needs on a Debian/Ubuntu machine: the system libraries MuJoCo's
# headless (EGL) renderer loads, then the package itself with its test extra, at the exact
# versions of uv.lock (the package set the README's figures were measured with).
#
#   bash scripts/install.sh            the locked versions (uv.lock), every file checked by its hash
#   bash scripts/install.sh --latest   the newest releases pyproject.toml allows instead
#
# Where it installs: into the virtual environment that is active when the script runs
# ($VIRTUAL_ENV); otherwise into $NEUROCB_VENV (default: the project's own .venv/, made here,
# once, from $PYTHON or the first python3 on PATH), so that nothing is installed into a system
# Python (which Debian and Ubuntu mark externally managed, PEP 668). Afterwards .venv/bin/neurocb
# and .venv/bin/python work from any shell, activated or not.
#
# Packages are installed with uv (https://docs.astral.sh/uv/): the one on PATH, or one installed
# into the environment from PyPI with pip.
#
#   NEUROCB_EXTRAS       the extras to install (default: test; CI adds nwb, neo, and spark where Java exists)
#   NEUROCB_WHEEL_EXTRAS extras added only where their packages install from wheels for this Python
#                        (CI: nest, whose NEST simulator has no sdist worth building here)
#   NEUROCB_LATEST=1     the same as --latest
#   NEUROCB_VENV         where to make the environment when none is active, relative to the
#                        repository's root (default: .venv)
#
# uv pip install adds and re-pins packages; it removes none that the lock dropped: for exactly the
# locked set, remove the environment and run this again. In a virtual environment of your own it
# re-pins the packages neurocb shares with it to the lock's versions.
#
# Refreshing the lock (docs/reproducibility.md): `uv lock --upgrade`, then re-measure what the
# README quotes and regenerate tests/data/reference/ (scripts/reference_metrics.py).
set -euo pipefail
self="$0"

latest=""
case "${NEUROCB_LATEST:-}" in
  ""|0|false|no) ;;
  *) latest=1 ;;
esac
for arg in "$@"; do
  case "$arg" in
    --latest) latest=1 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$self" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "error: unknown option $arg (expected --latest or --help)" >&2; exit 2 ;;
  esac
done
cd "$(dirname "$self")/.."

extras="${NEUROCB_EXTRAS:-test}"
wheel_extras="${NEUROCB_WHEEL_EXTRAS:-}"
venv="${NEUROCB_VENV:-.venv}"
base=""

if [ -n "${VIRTUAL_ENV:-}" ]; then
  py="$VIRTUAL_ENV/bin/python"
  echo "installing into the active virtual environment $VIRTUAL_ENV"
else
  base="${PYTHON:-$(command -v python3 || true)}"
  if [ -z "$base" ]; then
    echo "error: no python3 on PATH; install Python >= 3.11 (apt-get install python3) or set PYTHON=/path/to/python3" >&2
    exit 1
  fi
  py="$venv/bin/python"
  "$base" -c 'import sys; sys.exit(sys.version_info < (3, 11))' || {
    echo "error: $base is Python $("$base" -c 'import platform; print(platform.python_version())'); neurocb needs >= 3.11 (MuJoCo 4 does; set PYTHON=...)" >&2
    exit 1
  }
fi
# A venv left without pip (one made before python3.X-venv was installed), or on a Python older
# than 3.11 (made before MuJoCo 4), is made again; a folder that is not a venv is never cleared.
make_venv=""
if [ -z "${VIRTUAL_ENV:-}" ]; then
  if [ -e "$venv" ] && [ ! -f "$venv/pyvenv.cfg" ]; then
    echo "error: $venv exists and is not a virtual environment: set NEUROCB_VENV to a new folder" >&2
    exit 1
  fi
  if ! "$py" -m pip --version >/dev/null 2>&1 \
     || ! "$py" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
    make_venv=1
  fi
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
  echo "creating the project's virtual environment $venv/ with $base"
  "$base" -m venv --clear "$venv"
fi
"$py" -c 'import sys; sys.exit(sys.version_info < (3, 11))' || {
  echo "error: $py is Python $("$py" -c 'import platform; print(platform.python_version())'); neurocb needs >= 3.11" >&2
  exit 1
}

uv="$(command -v uv || true)"
if [ -z "$uv" ]; then
  bindir="$("$py" -c 'import sys, os; print(os.path.join(sys.prefix, "bin"))')"
  if [ ! -x "$bindir/uv" ]; then
    "$py" -m pip --version >/dev/null 2>&1 || {
      echo "error: no uv on PATH and no pip in $("$py" -c 'import sys; print(sys.prefix)') to install it with (pip install uv, or see https://docs.astral.sh/uv/)" >&2
      exit 1
    }
    "$py" -m pip install -q --disable-pip-version-check "uv>=0.13" || {
      echo "error: could not install uv from PyPI with pip (above)" >&2
      exit 1
    }
  fi
  uv="$bindir/uv"
fi
export UV_PYTHON="$py"
# uv trusts the certificates of the system's store, as pip does (a proxy's CA installed there
# included), not only the ones it was built with; UV_SYSTEM_CERTS=0 turns that off.
export UV_SYSTEM_CERTS="${UV_SYSTEM_CERTS:-1}"

flags() {  # --extra E for every extra named in $1 (comma-separated)
  local e
  for e in ${1//,/ }; do printf -- '--extra %s ' "$e"; done
}

install_set() {  # $1: extras; then extra arguments to uv pip install
  local set="$1"; shift
  if [ -n "$latest" ]; then
    "$uv" pip install -q --upgrade "$@" -e ".[$set]"
  else
    local req rc=0
    req="$(mktemp)"
    # shellcheck disable=SC2046
    "$uv" export -q --locked --format requirements-txt --no-emit-project --no-header $(flags "$set") -o "$req" || {
      rm -f "$req"
      echo "error: uv export failed (above); if uv.lock no longer matches pyproject.toml, refresh it with '$uv lock' (docs/reproducibility.md)" >&2
      return 1
    }
    "$uv" pip install -q --require-hashes "$@" -r "$req" && "$uv" pip install -q --no-deps -e . || rc=$?
    rm -f "$req"
    return $rc
  fi
}

install_set "$extras"
for extra in ${wheel_extras//,/ }; do
  if ! out="$(install_set "$extras,$extra" --only-binary nest-simulator --only-binary pyNN 2>&1)"; then
    if grep -qiE "wheel|building from source" <<<"$out"; then
      echo "no wheels of extra $extra for this Python: the tests that need it skip"
    else
      printf '%s\n' "$out" | tail -20 >&2
      echo "error: extra $extra failed to install (above)" >&2
      exit 1
    fi
  fi
done
what="uv.lock's versions"
[ -n "$latest" ] && what="the newest releases pyproject.toml allows"
echo "installed ($what): $("$py" -c 'import importlib.metadata as m; print(", ".join(p + " " + m.version(p) for p in ("mujoco", "numpy", "scipy", "numba")))')"
echo "installed: $("$py" -c 'import sys; print(sys.prefix)')/bin/neurocb"
