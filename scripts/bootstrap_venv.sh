#!/usr/bin/env bash
# Create or refresh the repository's virtual environment at .venv/ and install the five packages.
# The venv is rebuilt when requirements*.txt or a package's setup.py changed since the last install.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo/.venv"
python="${PYTHON:-python3}"
stamp_file="$venv/.auv_mrafc_stamp"
stamp="$(cat "$repo"/requirements*.txt "$repo"/auv_*/setup.py | sha256sum | cut -d' ' -f1)"

if [[ -f "$stamp_file" && "$(cat "$stamp_file")" == "$stamp" ]]; then
  exit 0
fi
echo "[bootstrap] setting up $venv (first run or requirements changed)" >&2
if [[ ! -x "$venv/bin/python" ]]; then
  # A parent venv's ROS bootstrap marker would stop rclpy from importing in the new venv.
  env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE -u VIRTUAL_ENV "$python" -m venv "$venv"
fi
pip=("$venv/bin/python" -m pip --disable-pip-version-check -q)
"${pip[@]}" install --upgrade pip
"${pip[@]}" install -r "$repo/requirements-dev.txt"
"${pip[@]}" install --no-deps --config-settings editable_mode=compat -e "$repo/auv_msgs_py" -e "$repo/auv_sim" -e "$repo/auv_guidance" \
  -e "$repo/auv_control" -e "$repo/auv_eval"
"$venv/bin/python" -c "import rclpy, auv_msgs_py, auv_sim, auv_guidance, auv_control, auv_eval"
echo "$stamp" > "$stamp_file"
echo "[bootstrap] ready" >&2
