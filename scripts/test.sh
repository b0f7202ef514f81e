#!/usr/bin/env bash
# Run every test (sets up .venv first if needed). Extra arguments go to pytest, e.g. -m slow.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup_env.sh
export PYTHONUNBUFFERED=1
exec .venv/bin/python -m pytest "$@"
