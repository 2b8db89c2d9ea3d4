#!/usr/bin/env bash
# Install neurocb and what it needs on a Debian/Ubuntu machine: the system libraries MuJoCo's
# headless (EGL) renderer loads, then the package itself with its test extra.
set -euo pipefail
cd "$(dirname "$0")/.."

DEBIAN_PACKAGES=(libegl1 libgl1-mesa-dri libopengl0)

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

python -m pip install -q --disable-pip-version-check -e '.[test,nwb,neo]'
