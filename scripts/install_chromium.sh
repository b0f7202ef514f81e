#!/usr/bin/env bash
# Install Chromium from the distribution's packages where it is missing: the browser test of
# `orbit-gnc report` (ros_ws/src/orbit_gnc/test/test_report_html.py) loads the HTML in it.
# Never fails: without root or apt-get (or when the install fails) it says why, and that test
# is skipped with the same reason. Called by scripts/setup_env.sh; ORBIT_GNC_NO_CHROMIUM=1 skips it.
set -uo pipefail
for exe in chromium chromium-browser google-chrome; do
  if command -v "$exe" >/dev/null 2>&1; then
    exit 0
  fi
done
if [ "${ORBIT_GNC_NO_CHROMIUM:-}" = 1 ]; then
  echo "[setup] chromium: not installed (ORBIT_GNC_NO_CHROMIUM=1): the HTML report's browser test will be skipped"
  exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
  echo "[setup] chromium: not installed (no apt-get here): the HTML report's browser test will be skipped"
  exit 0
fi
sudo=()
if [ "$(id -u)" != 0 ]; then
  if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    sudo=(sudo -n)
  else
    echo "[setup] chromium: not installed (apt-get needs root): the HTML report's browser test will be skipped"
    exit 0
  fi
fi
log="${TMPDIR:-/tmp}/orbit_gnc_chromium_install.log"
echo "[setup] installing chromium (apt-get; log: $log)"
if "${sudo[@]}" apt-get update -qq >"$log" 2>&1 &&
   "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >>"$log" 2>&1; then
  echo "[setup] chromium: $(chromium --version 2>/dev/null | head -1)"
else
  tail -5 "$log" >&2
  echo "[setup] chromium: the apt-get install failed (log: $log): the HTML report's browser test will be skipped"
fi
exit 0
