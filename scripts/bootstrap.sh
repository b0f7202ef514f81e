#!/usr/bin/env bash
# Fresh machine to results in one command: set up .venv, then run the main job:
# the LEO paper's MPC scenario as a ROS 2 node graph over DDS (orbit_sim_node + orbit_mpc_node,
# lockstep), recorded to a rosbag2 MCAP folder under bags/, with the metrics printed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup_env.sh
bag="bags/leo_mpc_$(date +%Y%m%d_%H%M%S)"
mkdir -p bags
.venv/bin/orbit-gnc launch leo_mpc --bag "$bag" "$@"
echo
echo "Recorded bag: $bag   (inspect: .venv/bin/orbit-gnc bag info $bag; figures: .venv/bin/orbit-gnc bag plot $bag --out results/$(basename $bag))"
