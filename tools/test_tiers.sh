#!/usr/bin/env bash
# Copyright 2026 The leg_controller Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

# Run the test suite by tiers (pytest markers, see pytest.ini): `make test` and `make test-fast`.
#
#   tools/test_tiers.sh all    every tier: first all but the `alone` tests on TEST_WORKERS
#                              pytest-xdist workers (default 2), then the `alone` tests one
#                              at a time (timing-sensitive: a realtime kill or freeze, a
#                              stalled recorder; next to another graph on two cores they
#                              failed now and then). test/conftest.py gives every worker its
#                              own ROS domain and, in the workers, puts the graph and slow
#                              tests first, the unit tests last (the short ones fill the end).
#                              --dist loadfile: a file's tests stay in one worker, so a
#                              module fixture (test_graph_sim's walk, test_colcon's build)
#                              runs once and two tests of one file never overlap.
#   tools/test_tiers.sh fast   only the unit and node tiers (pure core, in-process nodes),
#                              the same way.
#
# Arguments after the stage name go to pytest. For `all`, arguments replace the defaults:
# one plain pytest run with exactly those arguments (`make test PYTEST_ARGS='-k lint'`).
# pytest's exit status 5 (no tests collected) is never silent: it comes with an error.

set -uo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PY="${VENV:-$REPO/.venv}/bin/python"
WORKERS="${TEST_WORKERS:-2}"
XDIST=(-n "$WORKERS" --dist loadfile)
FAST='unit or node'

cd "$REPO" || exit 1
what="${1:-all}"
shift || true

run() {  # run LABEL PYTEST_ARGS...; prints the stage's time; returns pytest's status
  local label="$1" start status
  shift
  start=$(date +%s)
  echo "== tests: $label: pytest $*"
  "$PY" -m pytest "$@"
  status=$?
  echo "== tests: $label: exit $status after $(( $(date +%s) - start )) s"
  return $status
}

case "$what" in
  fast)
    run "$FAST" -m "$FAST" "${XDIST[@]}" "$@"
    status=$?
    if (( status == 5 )); then
      echo 'test_tiers: error: no test of the unit and node tiers was selected' >&2
    fi
    exit $status
    ;;
  all)
    if (( $# )); then
      run 'selected' "$@"
    else
      run 'every tier but alone' -m 'not alone' "${XDIST[@]}"
      parallel=$?
      run 'alone, one at a time' -m alone
      alone=$?
      (( parallel == 5 || alone == 5 )) && echo 'test_tiers: error: a stage collected no test' >&2
      (( parallel != 0 )) && exit $parallel
      exit $alone
    fi
    status=$?
    if (( status == 5 )); then
      echo "test_tiers: error: no test was collected${*:+ with the arguments: $*}" >&2
    fi
    exit $status
    ;;
  *)
    echo "usage: $0 all|fast [pytest arguments]" >&2
    exit 2
    ;;
esac
