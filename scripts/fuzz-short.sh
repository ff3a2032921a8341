#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Short bounded libFuzzer runs of every pnt fuzz target (tests/fuzz), for the
# test command. Builds the targets with clang -fsanitize=fuzzer,address,
# undefined in a separate build folder, seeds each from its committed corpus
# plus files made by pnt's own saver (make_seeds), runs each for
# FUZZ_SECONDS (default 30), and fails on any crash, leak, timeout or failed
# invariant. A crash leaves its input in $FUZZ_BUILD/artifacts/<target>/:
# copy it to tests/fuzz/regressions/<target>/ (the fuzz_replay_<target> CTest
# test then replays it forever) and fix the bug.
#
# Environment: FUZZ_SECONDS (per target), FUZZ_BUILD (build folder, default
# build/fuzz), FUZZ_TARGETS (default: all built), FUZZ_JOBS (build jobs, 2).
# Total time with the defaults: ~30 s build + 3 targets x 30 s.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${FUZZ_SECONDS:-30}
build=${FUZZ_BUILD:-$root/build/fuzz}
jobs=${FUZZ_JOBS:-2}
cc=${FUZZ_CC:-clang}
cxx=${FUZZ_CXX:-clang++}

if ! command -v "$cc" >/dev/null; then
  echo "fuzz: $cc not found (scripts/setup.sh installs clang and libFuzzer)" >&2
  exit 1
fi
mkdir -p "$build"
generator=(); command -v ninja >/dev/null && generator=(-G Ninja)
echo "fuzz: building targets in $build"
cmake -S "$root/tests/fuzz" -B "$build" "${generator[@]}" -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$build.configure.log" 2>&1 \
  || { cat "$build.configure.log"; exit 1; }
cmake --build "$build" -j "$jobs" --target pnt_fuzzers > "$build.build.log" 2>&1 \
  || { tail -n 60 "$build.build.log"; exit 1; }

targets=${FUZZ_TARGETS:-$(cd "$build" && ls fuzz_* 2>/dev/null | grep -v '^fuzz_replay_' | sed 's/^fuzz_//' | sort)}
[ -n "$targets" ] || { echo "fuzz: no targets built" >&2; exit 1; }

# Fresh seeds from the saver, so a format change never leaves stale seeds.
seeds="$build/seeds"
rm -rf "$seeds"; mkdir -p "$seeds/deserialize" "$seeds/grid_api" "$seeds/schedule_state"
"$build/pnt_fuzz_make_seeds" "$seeds"

status=0
summary=()
for t in $targets; do
  corpus="$build/corpus/$t"      # grows across runs; never inside the repo
  artifacts="$build/artifacts/$t"
  mkdir -p "$corpus" "$artifacts"
  inputs=("$corpus")
  for d in "$root/tests/fuzz/corpus/$t" "$root/tests/fuzz/regressions/$t" "$seeds/$t"; do
    [ -d "$d" ] && inputs+=("$d")
  done
  dict=(); [ -f "$root/tests/fuzz/$t.dict" ] && dict=(-dict="$root/tests/fuzz/$t.dict")
  log="$build/$t.log"
  echo "fuzz: $t for ${seconds}s (log $log)"
  set +e
  "$build/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=4096 -print_final_stats=1 -artifact_prefix="$artifacts/" "${dict[@]}" \
    "${inputs[@]}" > "$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n1)
  cov=$(grep -Eo 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+' "$log" | tail -n1 || true)
  if [ $rc -ne 0 ]; then
    status=1
    echo "fuzz: $t FAILED (exit $rc); input(s) in $artifacts:" >&2
    ls -1 "$artifacts" >&2 || true
    grep -E 'invariant failed|ERROR: |runtime error|SUMMARY' "$log" | head -n 20 >&2 || true
    summary+=("$t: FAILED after ${execs:-?} executions")
  else
    summary+=("$t: ${execs:-?} executions, ${cov:-no coverage line}, no crash")
  fi
done
printf 'fuzz: %s\n' "${summary[@]}"
exit $status
