#!/usr/bin/env bash
# The README's main command: set-up, build, and the main job on the project's own character:
# what the file holds, its body regions, the rest-pose sphere fit written to out/, and the
# spheres refitted on every frame of every clip (short run: 10 fps).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build_dir="${SPHERIG_BUILD_DIR:-build}"
character="${1:-data/humanoid.glb}"
mkdir -p out
"$build_dir/examples/spherig" info "$character"
echo
"$build_dir/examples/spherig" regions "$character"
echo
"$build_dir/examples/spherig" fit "$character" -o out/spheres.json
echo
"$build_dir/examples/spherig" play "$character" --spheres out/spheres.json --fps 10 -o out/frames.csv
echo
echo "wrote out/spheres.json, out/spheres.sphb and out/frames.csv (formats: docs/refit.md)"
