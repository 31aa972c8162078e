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
#   tools/test_tiers.sh all    the unit and node tiers, then the graph and slow tiers, each
#                              stage with pytest-xdist (TEST_WORKERS processes, default 2;
#                              test/conftest.py gives every worker its own ROS domain).
#                              Both stages run even if the first fails.
#   tools/test_tiers.sh fast   only the unit and node tiers (pure core, in-process nodes).
#
# Arguments after the stage name go to pytest. For `all`, arguments replace the tiers: one
# plain pytest run with exactly those arguments (`make test PYTEST_ARGS='-k lint'`).
# Exit status: 0 when every stage passed; else the first failing stage's pytest status.
# pytest's 5 (no tests collected) is never silent: without arguments every stage must
# collect tests, so an empty stage is an error with a message; with arguments it is an
# error only when nothing at all was selected.

set -uo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PY="${VENV:-$REPO/.venv}/bin/python"
WORKERS="${TEST_WORKERS:-2}"
XDIST=(-n "$WORKERS" --dist worksteal)
FAST='unit or node'
REST='graph or slow'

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
      status=$?
      if (( status == 5 )); then
        echo "test_tiers: error: no test matched the arguments: $*" >&2
      fi
      exit $status
    fi
    final=0
    for tiers in "$FAST" "$REST"; do
      run "$tiers" -m "$tiers" "${XDIST[@]}"
      status=$?
      if (( status == 5 )); then
        echo "test_tiers: error: the tiers '$tiers' collected no test" >&2
      fi
      if (( status != 0 && final == 0 )); then
        final=$status
      fi
    done
    exit $final
    ;;
  *)
    echo "usage: $0 all|fast [pytest arguments]" >&2
    exit 2
    ;;
esac
