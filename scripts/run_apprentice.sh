#!/usr/bin/env bash
# The main job: the full apprentice scenario in simulation, writing a report.
#
#   scripts/run_apprentice.sh [--scenario 3d] [--out DIR] [other apprentice_scenario options]
#
# Sets the workspace up (idempotent), brings the node graph up as separate processes, and
# runs: watch (the human imitates the robot, 97 poses: 88 train, 9 test), training of the
# classic and fuzzy models, a live follow of a demonstration (recorded to MCAP), repeat,
# sleep. Prints the report's path and the follow errors per joint.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
set +u
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
set -u
exec ros2 run eye_arm_nodes apprentice_scenario "$@"
