#!/usr/bin/env bash
# Create or refresh the repository's virtual environment at .venv/ and install the five packages.
#
#   scripts/bootstrap_venv.sh            # runtime and development requirements (the tests, bench/)
#   scripts/bootstrap_venv.sh --runtime  # runtime requirements only (the main job: ~17 s less to install)
#
# The venv is refreshed when requirements*.txt or a package's setup.py changed since the last install;
# a runtime-only venv asked for the development requirements gets them added.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo/.venv"
python="${PYTHON:-python3}"
level="dev" requirements="requirements-dev.txt" tag=""  # tag: what the stamp adds for this level
case "${1:-}" in
  --runtime) level="runtime" requirements="requirements.txt" tag=" runtime" ;;
  "") ;;
  *) echo "bootstrap_venv: unknown argument '$1' (--runtime or nothing)" >&2; exit 2 ;;
esac
stamp_file="$venv/.auv_mrafc_stamp"
stamp="$(cat "$repo"/requirements*.txt "$repo"/auv_*/setup.py | sha256sum | cut -d' ' -f1)"
installed="$(cat "$stamp_file" 2>/dev/null || true)"  # "<hash>" (dev) or "<hash> runtime"
pip=("$venv/bin/python" -m pip --disable-pip-version-check -q)
# Install speed, measured on a fresh clone (2 cores): --no-compile skips byte-compiling every module
# of the ~660 MB of wheels (32 -> 16 s; warm_bytecode.py compiles what the code imports); the five packages
# are built with the venv's own setuptools instead of one isolated build environment each (18 -> 8 s
# with the pin below; setuptools >= 70.1 builds editable wheels without the `wheel` package).
build_tools=(pip==26.3.1 setuptools==75.8.0)
# What scripts/warm_bytecode.py compiles instead: the modules these trees import (--no-compile and
# PYTHONDONTWRITEBYTECODE=1 would otherwise have every process compile its imports again).
sources=("$repo/auv_msgs_py" "$repo/auv_sim" "$repo/auv_guidance" "$repo/auv_control" "$repo/auv_eval")
dev_sources=("$repo/tests" "$repo/bench")  # and, with the development requirements, these

if [[ "$installed" == "$stamp" || "$installed" == "$stamp$tag" ]]; then
  exit 0
fi
if [[ "$installed" == "$stamp runtime" ]]; then  # up to date, only the development requirements missing
  echo "[bootstrap] adding the development requirements to $venv" >&2
  "${pip[@]}" install --no-compile -r "$repo/requirements-dev.txt"
  "$venv/bin/python" "$repo/scripts/warm_bytecode.py" "${sources[@]}" "${dev_sources[@]}"
  echo "$stamp" > "$stamp_file"
  exit 0
fi
echo "[bootstrap] setting up $venv (first run or requirements changed; $level requirements)" >&2
if [[ ! -x "$venv/bin/python" ]]; then
  # A parent venv's ROS bootstrap marker would stop rclpy from importing in the new venv.
  env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE -u VIRTUAL_ENV "$python" -m venv "$venv"
fi
"${pip[@]}" install --upgrade "${build_tools[@]}"
"${pip[@]}" install --no-compile -r "$repo/$requirements"
"${pip[@]}" install --no-deps --no-build-isolation --config-settings editable_mode=compat -e "$repo/auv_msgs_py" -e "$repo/auv_sim" -e "$repo/auv_guidance" \
  -e "$repo/auv_control" -e "$repo/auv_eval"
"$venv/bin/python" -c "import rclpy, auv_msgs_py, auv_sim, auv_guidance, auv_control, auv_eval"
if [[ "$level" == "dev" ]]; then sources+=("${dev_sources[@]}"); fi
"$venv/bin/python" "$repo/scripts/warm_bytecode.py" "${sources[@]}"
echo "$stamp$tag" > "$stamp_file"
echo "[bootstrap] ready" >&2
