#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, -fsanitize=fuzzer,address,undefined) into build-fuzz/
# and runs each on its seed corpus for a bounded time, one after another. Fails on any crash,
# leak, hang or invariant report; the input that caused it is left as build-fuzz/findings/*.
#   bash scripts/fuzz.sh            # CI: 30 s per target
#   bash scripts/fuzz.sh 3600       # the longer run of docs/reliability.md: an hour per target
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
build_dir="${SPHERIG_FUZZ_BUILD_DIR:-build-fuzz}"
clang_cxx="${CLANG_CXX:-$(command -v clang++-14 || command -v clang++ || true)}"
if [ -z "$clang_cxx" ]; then
  echo "spherig fuzz: clang++ not found (Debian: clang-14 libfuzzer-14-dev libclang-rt-14-dev)" >&2
  exit 1
fi
# A build that already has the fuzz targets (build-asan/ of `scripts/test.sh --sanitize`) is
# reused as it is; otherwise build-fuzz/ is configured for them alone.
if ! grep -qs '^SPHERIG_FUZZ:BOOL=ON' "$build_dir/CMakeCache.txt"; then
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$clang_cxx" \
    -DSPHERIG_FUZZ=ON -DSPHERIG_TESTS=OFF "${launcher[@]}" >/dev/null
fi
cmake --build "$build_dir" --parallel "$(nproc)" --target fuzz_gltf_loader fuzz_fit fuzz_sphere_file

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
mkdir -p "$build_dir/findings"
status=0
for target in gltf_loader fit sphere_file; do
  # The working corpus grows across runs; the committed seeds are read alongside it and never
  # written. (data/humanoid.glb is too big a seed: at 0.8 MB each mutation would cost ~50 ms.)
  work="$build_dir/corpus/$target"
  mkdir -p "$work"
  seeds=(tests/fuzz/corpus/$target)
  # The fit input is at most 393 bytes (tests/fuzz/fit_input.h): allow all of it from the start.
  limits=(-max_len=65536)
  [ "$target" = fit ] && limits=(-max_len=400 -len_control=0)
  echo "spherig fuzz: $target for ${seconds}s"
  if ! "$build_dir/tests/fuzz/fuzz_$target" "$work" "${seeds[@]}" -max_total_time="$seconds" \
      -timeout=10 -rss_limit_mb=2048 "${limits[@]}" -print_final_stats=1 \
      -artifact_prefix="$build_dir/findings/$target-" 2>"$build_dir/fuzz_$target.log"; then
    status=1
    echo "spherig fuzz: $target FAILED, see $build_dir/fuzz_$target.log and $build_dir/findings/" >&2
    tail -n 40 "$build_dir/fuzz_$target.log" >&2
  fi
  grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|#[0-9]+ *DONE)" "$build_dir/fuzz_$target.log" || true
done
exit "$status"
