#!/usr/bin/env bash
# The README's test command: set-up, build, and the whole test suite (ctest). Exits non-zero on
# any failure. `--sanitize` builds into build-asan/ with clang, AddressSanitizer + UBSan and reruns
# it; that build also holds the libFuzzer targets, so scripts/fuzz.sh can reuse it (.ci/run does).
set -euo pipefail
cd "$(dirname "$0")/.."
args=(-DSPHERIG_TESTS=ON -DSPHERIG_WERROR=ON)
if [ "${1:-}" = "--sanitize" ]; then
  export SPHERIG_BUILD_DIR="${SPHERIG_BUILD_DIR:-build-asan}"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  # The CGAL oracle checks the same code in the plain build; under the sanitizers it only costs.
  args+=(-DSPHERIG_SANITIZE=address,undefined -DSPHERIG_CGAL_ORACLE=OFF
    -DCMAKE_CXX_COMPILER="${CLANG_CXX:-clang++-14}" -DSPHERIG_FUZZ=ON)
fi
bash scripts/setup.sh "${args[@]}"
ctest --test-dir "${SPHERIG_BUILD_DIR:-build}" --output-on-failure --parallel "$(nproc)"
