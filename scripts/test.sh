#!/usr/bin/env bash
# Run every test of the workspace: set-up (idempotent), then at once the packages' tests
# under `colcon test` and the workspace system tests in tests/ (real processes over DDS).
#
#   scripts/test.sh [pytest options for tests/, e.g. --run-slow or -k follow]
#   TEST_WORKERS=0 scripts/test.sh      tests/ in one pytest process, no xdist workers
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
# Two lanes at once, on domains that cannot meet (tests/conftest.py): the packages' tests under
# `colcon test` on ROS domains 200-224, and the ros2 command's unit tests with the workspace
# system tests (tests/) in TEST_WORKERS pytest-xdist workers (default 2; 0: one process) on
# 50-74 and 75-99. Each file's tests stay on one worker (--dist loadfile), the long modules
# first.
workers=${TEST_WORKERS:-2}
pkg_log=$(mktemp)
trap 'rm -f "$pkg_log" "$pkg_log.rc"' EXIT
echo "[test] colcon test (package tests), beside the tests of tests/; its output follows theirs"
( export ROS_DOMAIN_ID=200
  rc=0
  colcon test --base-paths src --event-handlers console_cohesion+ summary+ \
    --pytest-args -q -p no:cacheprovider || rc=1
  echo $rc > "$pkg_log.rc" ) > "$pkg_log" 2>&1 &
pkg_pid=$!

echo "[test] the ros2 command's unit tests and the workspace system tests (tests/, $workers workers)"
xdist=()
if [ "$workers" != 0 ]; then
  xdist=(-n "$workers" --dist loadfile --no-loadscope-reorder)
fi
ROS_DOMAIN_ID=25 python -m pytest tools/ros2cli_lite/test tests -ra -p no:cacheprovider \
  --durations=25 "${xdist[@]}" "$@" || status=1

wait "$pkg_pid" || true
echo "[test] colcon test (package tests): its output"
cat "$pkg_log"
[ "$(cat "$pkg_log.rc" 2>/dev/null)" = 0 ] || status=1
echo "[test] colcon test-result"
colcon test-result --verbose || status=1

echo "[test] all tests took $(( $(date +%s) - start )) s; $([ $status = 0 ] && echo PASSED || echo FAILED)"
exit $status
