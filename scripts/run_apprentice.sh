#!/usr/bin/env bash
# The main job: the full apprentice scenario in simulation, writing a report.
# Wired by the node-graph issue (eye_arm_nodes bringup); until then it says so.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
set +u; . "$root/scripts/env.sh"; set -u
if ! ros2 pkg executables eye_arm_nodes 2>/dev/null | grep -q 'apprentice_scenario'; then
  echo "run_apprentice: the scenario executable (eye_arm_nodes apprentice_scenario) is not built yet" >&2
  exit 2
fi
exec ros2 run eye_arm_nodes apprentice_scenario "$@"
