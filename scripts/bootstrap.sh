#!/usr/bin/env bash
# Fresh machine to results in one command: set up .venv, then run the main job.
# Main job: the LEO paper's MPC scenario run in-process with every comparison run,
# writing results/leo/{results.json,report.md,*.png}.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup_env.sh
exec .venv/bin/orbit-gnc experiment leo --out results/leo "$@"
