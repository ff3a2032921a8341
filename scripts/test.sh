#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The test command: installs dependencies, then builds and runs every test
#   house     the machine-checkable house rules (scripts/check-house.sh)
#   release   release build (RelWithDebInfo), all tests
#   o3        optimised build (Release, -O3), all tests: undefined behaviour
#             and uninitialised reads often show only at -O3
#   python    Python bindings + Mitsuba 3 integrator: pytest in build/venv
#             (llvm_ad_rgb variant on the CPU; scripts/setup-python.sh)
#   valgrind  Valgrind memcheck of the core unit tests and of every fuzz
#             replay over its corpus and regressions (release binaries):
#             uninitialised reads fail here at any optimisation level
#   asan      AddressSanitizer + UndefinedBehaviorSanitizer build, all tests
#             but `nosan`
#   tsan      ThreadSanitizer build, the `threaded` tests
#   fuzz      short libFuzzer runs of every fuzz target (scripts/fuzz-short.sh)
# Usage: scripts/test.sh [stage...]   (default: all, in this order; valgrind
#   needs release)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${PNT_JOBS:-$(nproc)}
stages=("$@")
[ ${#stages[@]} -gt 0 ] || stages=(house release o3 python valgrind asan tsan fuzz)

scripts/setup.sh

want() { local s; for s in "${stages[@]}"; do [ "$s" = "$1" ] && return 0; done; return 1; }

stage_start=0
begin() { stage_start=$(date +%s); echo; echo "=== $1"; }
end() { echo "=== $1 done in $(( $(date +%s) - stage_start )) s"; }

# configure_build DIR [cmake args...]
configure_build() {
  local dir=$1; shift
  cmake -S "$root" -B "$dir" -G Ninja "$@" > "$dir.configure.log" 2>&1 ||
    { cat "$dir.configure.log"; return 1; }
  grep -E "^-- pnt" "$dir.configure.log" || true
  cmake --build "$dir" -j "$jobs"
}

run_ctest() {
  local dir=$1; shift
  (cd "$dir" && ctest --output-on-failure --timeout 900 -j "$jobs" "$@")
}

mkdir -p build

if want house; then
  begin "house rules"
  scripts/check-house.sh
  end house
fi
export POCL_CACHE_DIR="$root/build/pocl-cache"

if want release; then
  begin "release build + all tests"
  configure_build build/ci-release -DCMAKE_BUILD_TYPE=RelWithDebInfo
  run_ctest build/ci-release
  end release
fi

if want o3; then
  begin "optimised build (Release, -O3) + all tests"
  configure_build build/ci-o3 -DCMAKE_BUILD_TYPE=Release -DPNT_BUILD_BENCH=OFF
  run_ctest build/ci-o3
  end o3
fi

if want python; then
  begin "Python bindings + Mitsuba 3 integrator (pytest, llvm_ad_rgb)"
  # Dr.Jit's llvm_* variants need LLVM >= 15 that works: Debian 12's default
  # libLLVM-15 aborts in Dr.Jit's code generation, so point it at 19.
  DRJIT_LIBLLVM_PATH=${DRJIT_LIBLLVM_PATH:-/usr/lib/x86_64-linux-gnu/libLLVM-19.so} \
    build/venv/bin/python -m pytest -q -p no:cacheprovider python/tests
  end python
fi

if want valgrind; then
  begin "Valgrind memcheck of the core unit tests and the fuzz replays"
  memcheck=(valgrind --error-exitcode=9 --leak-check=full --errors-for-leak-kinds=definite,indirect
            --track-origins=yes -q)
  "${memcheck[@]}" build/ci-release/tests/core/pnt_core_tests --gtest_brief=1
  replays=(build/ci-release/tests/fuzz/fuzz_replay_*)
  [ -x "${replays[0]}" ] || { echo "valgrind: no fuzz replay binaries in build/ci-release" >&2; exit 1; }
  for replay in "${replays[@]}"; do
    target=${replay##*/fuzz_replay_}
    echo "memcheck: fuzz_replay_$target"
    "${memcheck[@]}" "$replay" "tests/fuzz/corpus/$target" "tests/fuzz/regressions/$target"
  done
  end valgrind
fi

if want asan; then
  begin "ASan + UBSan build + tests (label nosan skipped)"
  # intercept_tls_get_addr=0: GCC 12's sanitizer runtime guesses a glibc
  # 2.19 header in front of dynamic TLS blocks (a malloc'd block can land on
  # the offset it checks), reads two bogus words and LeakSanitizer's tracer
  # then dies at exit with "Tracer caught signal 11" (seen in CI after an
  # OpenCL test had passed: PoCL's threads use dynamic TLS). Fixed upstream
  # in LLVM 17 / GCC 14; the flag turns the guess off.
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:intercept_tls_get_addr=0
  export LSAN_OPTIONS="suppressions=$root/tests/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  configure_build build/ci-asan -DCMAKE_BUILD_TYPE=Debug -DPNT_SANITIZE=address,undefined,float-cast-overflow \
    -DPNT_BUILD_BENCH=OFF
  run_ctest build/ci-asan -LE nosan
  end asan
fi

if want tsan; then
  begin "TSan build + threaded tests"
  export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
  # Only the threaded test programs are built (by convention named
  # *_threaded_tests): nothing else runs in this stage.
  cmake -S "$root" -B build/ci-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPNT_SANITIZE=thread -DPNT_BUILD_BENCH=OFF > build/ci-tsan.configure.log 2>&1 ||
    { cat build/ci-tsan.configure.log; exit 1; }
  mapfile -t tsan_targets < <(ninja -C build/ci-tsan -t targets all |
    sed -n 's/^\([A-Za-z0-9_]*_threaded_tests\): phony$/\1/p')
  echo "threaded test programs: ${tsan_targets[*]}"
  cmake --build build/ci-tsan -j "$jobs" --target "${tsan_targets[@]}"
  run_ctest build/ci-tsan -L threaded -LE nosan
  end tsan
fi

if want fuzz && [ -x scripts/fuzz-short.sh ]; then
  begin "short fuzz runs"
  scripts/fuzz-short.sh
  end fuzz
fi

echo
echo "all requested stages passed: ${stages[*]}"
