#!/usr/bin/env bash
# Create .venv in the repository root and install every pinned dependency and both packages.
# Idempotent: a second run only checks. Used by scripts/bootstrap.sh and scripts/test.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install_chromium.sh   # the HTML report's browser test; never fails (says why it skips)
py="${PYTHON:-python3}"
stamp=.venv/.orbit_gnc_installed
want="$(cat requirements.txt requirements.lock ros_ws/src/*/setup.py | sha256sum | cut -c1-16)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  exit 0
fi
echo "[setup] creating .venv with $($py --version 2>&1)"
[ -x .venv/bin/python ] || "$py" -m venv .venv
log=.venv/pip-install.log
pip_quiet() {  # pip's own log goes to $log; shown only if the install fails
  if ! .venv/bin/python -m pip install --quiet "$@" >"$log" 2>&1; then
    grep -v '^WARNING: Location' "$log" | tail -40 >&2
    echo "[setup] pip install failed (full log: $log)" >&2
    exit 1
  fi
}
echo "[setup] installing pinned requirements (requirements.txt under requirements.lock)"
pip_quiet -r requirements.txt -c requirements.lock
echo "[setup] installing orbit_gnc_core and orbit_gnc (editable)"
pip_quiet --no-deps -e ros_ws/src/orbit_gnc_core -e ros_ws/src/orbit_gnc
echo "$want" > "$stamp"
echo "[setup] done: $(.venv/bin/python -c 'import rclpy, osqp, numpy; print("rclpy ok, osqp", osqp.__version__, "numpy", numpy.__version__)')"
