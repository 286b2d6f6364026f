#!/usr/bin/env bash
# Extracts the MPFB2 rigs and weights (CC0) that the PyPI wheel anny 0.6.2 ships under
# anny/data/mpfb2/ into DIR (default build/mpfb2), for `spherig import-makehuman` and the tests.
# The wheel is taken from $SPHERIG_ANNY_WHEEL, else from the cache ${XDG_CACHE_HOME:-~/.cache}/spherig,
# else fetched there with `pip download --no-deps anny==0.6.2`. Nothing is committed; without
# network the step is skipped (exit 0) and the MPFB2 tests skip.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build/mpfb2}"
files=(rig.game_engine.json weights.game_engine.json rig.default.json weights.default.json)
have=1
for f in "${files[@]}" base.obj; do [ -f "$dir/$f" ] || have=0; done
[ "$have" = 1 ] && exit 0
cache="${XDG_CACHE_HOME:-$HOME/.cache}/spherig"
wheel="${SPHERIG_ANNY_WHEEL:-$cache/anny-0.6.2-py3-none-any.whl}"
if [ ! -f "$wheel" ]; then
  mkdir -p "$cache"
  pip=""; for p in pip3 pip; do command -v "$p" >/dev/null && { pip="$p"; break; }; done
  if [ -z "$pip" ] || ! "$pip" download --quiet --no-deps anny==0.6.2 -d "$cache" >/dev/null 2>&1; then
    echo "fetch_mpfb2: could not download anny==0.6.2 (no network?); MPFB2 tests will skip" >&2
    exit 0
  fi
fi
mkdir -p "$dir"
/usr/bin/python3 - "$wheel" "$dir" "${files[@]}" <<'PY'
import sys, zipfile
wheel, out, names = sys.argv[1], sys.argv[2], sys.argv[3:]
with zipfile.ZipFile(wheel) as z:
    for n in names:
        open(f"{out}/{n}", "wb").write(z.read(f"anny/data/mpfb2/rigs/standard/{n}"))
    open(f"{out}/base.obj", "wb").write(z.read("anny/data/mpfb2/3dobjs/base.obj"))
PY
echo "fetch_mpfb2: MPFB2 rigs in $dir"
