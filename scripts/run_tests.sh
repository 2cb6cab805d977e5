#!/usr/bin/env bash
# README command 2: bootstrap .venv/ if needed, then run the whole test suite with pytest.
# Extra arguments go to pytest (e.g. `scripts/run_tests.sh -k allocation`).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE "$repo/scripts/bootstrap_venv.sh"
cd "$repo"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
exec env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE "$repo/.venv/bin/python" -m pytest "$@"
