#!/usr/bin/env bash
# The README's main command: set-up, build, and the main job on the project's own character.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build_dir="${SPHERIG_BUILD_DIR:-build}"
"$build_dir/examples/spherig" info data/humanoid.glb
