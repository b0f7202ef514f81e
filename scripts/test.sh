#!/usr/bin/env bash
# Run every test (sets up .venv first if needed). Extra arguments go to pytest, e.g. -m slow.
# Two pytest-xdist workers by default (ORBIT_GNC_TEST_WORKERS=N to change, 0 for one process):
# most tests wait on DDS processes, so two workers take well under half the serial time on two
# cores (docs/testing.md). Every test leases its own DDS domain and writes under tmp_path.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup_env.sh
export PYTHONUNBUFFERED=1
exec .venv/bin/python -m pytest -n "${ORBIT_GNC_TEST_WORKERS:-2}" "$@"
