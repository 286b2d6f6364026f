#!/usr/bin/env bash
# The README's main command: set-up, build, and the whole pipeline on the project's own
# character (or the glTF file given): what the file holds and its body regions, the rest-pose
# sphere fit and its report, every clip played with per-frame refit (10 fps) and exported as an
# animated glTF, the self-collision summary against the exact mesh, the paper's torso
# experiment, pictures (three views of the rest fit, a contact sheet of the clip with the most
# contacts, a turntable), figures of the CSVs, and out/report.md linking it all.
#   bash scripts/demo.sh [CHARACTER.glb]
# Environment: SPHERIG_OUT (default out), SPHERIG_BUILD_DIR (default build),
# SPHERIG_DEMO_SETUP=0 to skip scripts/setup.sh (binaries already built). Long steps show
# progress on a terminal only, never when CI is set or stderr is not a terminal.
set -euo pipefail
cd "$(dirname "$0")/.."
[ "${SPHERIG_DEMO_SETUP:-1}" = 0 ] || bash scripts/setup.sh
build_dir="${SPHERIG_BUILD_DIR:-build}"
character="${1:-data/humanoid.glb}"
out="${SPHERIG_OUT:-out}"
spherig="$build_dir/examples/spherig"
python=/usr/bin/python3  # Debian's, with python3-matplotlib
[ -x "$python" ] || python=python3
stem="$(basename "${character%.*}")"
mkdir -p "$out/plots" "$out/cameras"
start=$SECONDS
step() { printf '\n== [%s/10] %s (%ds)\n' "$1" "$2" "$((SECONDS - start))"; }

step 1 "spherig info: what $character holds"
"$spherig" info "$character"
step 2 "spherig regions: body regions from the skeleton"
"$spherig" regions "$character"
step 3 "spherig fit: the rest-pose fit and its report -> $out/spheres.json"
"$spherig" fit "$character" -o "$out/spheres.json" | tee "$out/fit.txt"
step 4 "spherig play: every clip, spheres refitted per frame -> $out/frames.csv, $out/${stem}_spheres.glb"
"$spherig" play "$character" --spheres "$out/spheres.json" --fps 10 -o "$out/frames.csv" \
  --export "$out/${stem}_spheres.glb" | tee "$out/play.txt"
step 5 "spherig bench self-collision: sphere contacts against the exact mesh"
bench=("$spherig" bench self-collision "$character" --spheres "$out/spheres.json" --fps 10 --repeat 10)
"${bench[@]}" --csv "$out/self_collision.csv" | tee "$out/self_collision.txt"
"${bench[@]}" --json > "$out/self_collision.jsonl"
step 6 "spherig experiment: the paper's torso grid (M1 / M2 / M1-A) -> $out/experiment.md, $out/fi.csv"
"$spherig" experiment "$character" -o "$out/experiment.md" --fi-csv "$out/fi.csv" > /dev/null
grep "holds in" "$out/experiment.md"
step 7 "spherig render: the rest fit from the front, the side and three-quarter (512 px)"
render() {  # NAME ARGS...: one picture, its cameras beside it for the checks; prints its last line
  local name="$1"; shift
  "$spherig" render "$character" --spheres "$out/spheres.json" "$@" -o "$out/render_$name.png" \
    --cameras "$out/cameras/render_$name.json" | tail -1
}
for view in front side threequarter; do render "$view" --view "$view" --size 512 --spp 4 --translucent; done
step 8 "spherig render: contact sheet of the clip with the most contacts, turntable of the rest fit"
# The clip whose exact-mesh contacts are most frequent, from the bench's own JSON.
sheet_clip="$("$python" -c '
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
rows = [r for r in rows if r["clip"] != "all clips"]
print(max(rows, key=lambda r: r["tp"] + r["fn"])["clip"] if rows else "")' "$out/self_collision.jsonl")"
if [ -n "$sheet_clip" ]; then
  render sheet --clip "$sheet_clip" --sheet 6 --size 256 --translucent
fi
render turntable --turntable 8 --size 256 --translucent
step 9 "scripts/plot.py: figures of the CSVs -> $out/plots/"
if "$python" -c "import matplotlib" 2>/dev/null; then
  "$python" scripts/plot.py --frames "$out/frames.csv" --self-collision "$out/self_collision.csv" \
    --fi "$out/fi.csv" -o "$out/plots"
else
  echo "matplotlib missing (python3-matplotlib, scripts/setup.sh): no figures"
fi
step 10 "the report -> $out/report.md"
"$python" scripts/report.py "$out"
printf '\ndone in %ds: open %s/report.md\n' "$((SECONDS - start))" "$out"
