#!/usr/bin/env bash
# Run every test of the workspace: set-up (idempotent), the packages' tests under
# `colcon test`, then the workspace system tests in tests/ (real processes over DDS).
#
#   scripts/test.sh [pytest options for tests/, e.g. --run-slow or -k follow]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
start=$(date +%s)
bash scripts/setup.sh
set +u
# shellcheck disable=SC1091
. scripts/env.sh
set -u
status=0

echo "[test] colcon test (package tests)"
colcon test --base-paths src --event-handlers console_cohesion+ summary+ \
  --pytest-args -q -p no:cacheprovider || status=1
echo "[test] colcon test-result"
colcon test-result --verbose || status=1

echo "[test] the ros2 command's unit tests and the workspace system tests (tests/)"
python -m pytest tools/ros2cli_lite/test tests -ra -p no:cacheprovider --durations=25 "$@" || status=1

echo "[test] all tests took $(( $(date +%s) - start )) s; $([ $status = 0 ] && echo PASSED || echo FAILED)"
exit $status
