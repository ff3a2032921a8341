#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The house rules a machine can check (docs/architecture.md):
#   - no function longer than 100 lines, in C, C++, OpenCL C and Python:
#     lib/, include/, adapters/ (.cl files as C), python/ (the package, its
#     tests and bench); lizard, from the pinned virtual environment of
#     scripts/setup-python.sh;
#   - no product function (lib/, include/, adapters/, python/pnt/) with more
#     than 8 parameters: past 8 the arguments are a record that wants a
#     struct (the trackers' own descriptors hold 5-7 fields per call); 8
#     leaves room for the usual out-pointer, RNG and count triplets;
#   - the exceptions to both are scripts/house-allowlist.txt, each with its
#     value and reason, exactly PNT_HOUSE_ALLOWED of them (below);
#   - no adapter keeps an error channel of its own (one channel: the core's
#     pnt_set_error / pnt_last_error_message), nor a private wrapper of it
#     (one internal name: pnt_fail, lib/internal/pnt_fail.h);
#   - every public header lives under a pnt/ include folder;
#   - every source file carries an SPDX-License-Identifier line (LICENSE);
#   - pbrt_patch/README.md states the patch's size (git apply --numstat);
#   - one variable per CMake test ENVIRONMENT string (see below).
# (That every public header compiles alone is the tests/headers target.)
# Usage: scripts/check-house.sh
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${PNT_VENV:-build/venv}
fail=0

# The allowlist's size: raise it only together with a reviewed entry.
PNT_HOUSE_ALLOWED=12
max_lines=100
max_params=8
allowlist=scripts/house-allowlist.txt
product=$(git ls-files 'lib/*.c' 'lib/*.h' 'include/*.h' 'include/*.hpp' 'adapters/*.c' \
            'adapters/*.h' 'adapters/*.cc' 'adapters/*.cpp' 'adapters/*.hpp' 'adapters/*.cl' \
            'python/pnt/*.py')
others=$(git ls-files 'python/*.py' | grep -v '^python/pnt/' || true)
# .cl files are read as C (lizard knows no OpenCL C; its C reader parses
# kernels, address space qualifiers included). -w lists every function past
# one limit; the parameter limit is for product code only.
warnings=$({ printf '%s\n' $product | "$venv/bin/lizard" -l c -l cpp -l python -C 100000 \
               -a "$max_params" -L "$max_lines" -w -f /dev/stdin
             printf '%s\n' $others | "$venv/bin/lizard" -l python -C 100000 -a 100000 \
               -L "$max_lines" -w -f /dev/stdin; } 2>&1 || true)
if ! "$venv/bin/python" scripts/house_limits.py "$allowlist" "$PNT_HOUSE_ALLOWED" \
     "$max_lines" "$max_params" <<<"$warnings"; then
  fail=1
fi

channels=$(git grep -nE '_last_error(_message)?\s*\(' -- lib adapters include |
           grep -vE 'pnt_last_error_message|pnt_clear_last_error' || true)
if [ -n "$channels" ]; then
  echo "check-house: an error channel beside the core's:" >&2
  echo "$channels" >&2
  fail=1
fi

# One internal name for reporting (lib/internal/pnt_fail.h): a call of
# pnt_set_error with a status variable is a private wrapper around it.
wrappers=$(git grep -nP 'pnt_set_error\((?!PNT_|\s*$)' -- lib adapters ':!lib/error.c' || true)
if [ -n "$wrappers" ]; then
  echo "check-house: a private wrapper of pnt_set_error; use pnt_fail (lib/internal/pnt_fail.h):" >&2
  echo "$wrappers" >&2
  fail=1
fi

stray=$(git ls-files 'adapters/*/include/*.h' 'adapters/*/include/*.hpp' |
        grep -v '/include/pnt/' || true)
if [ -n "$stray" ]; then
  echo "check-house: public headers outside an include/pnt/ folder:" >&2
  echo "$stray" >&2
  fail=1
fi

unlicensed=$(git ls-files '*.c' '*.h' '*.cc' '*.cpp' '*.hpp' '*.cl' '*.py' '*.sh' \
               '*.cmake' 'CMakeLists.txt' '*/CMakeLists.txt' |
             grep -v -e '/corpus/' -e '/regressions/' |
             xargs grep -L 'SPDX-License-Identifier' || true)
if [ -n "$unlicensed" ]; then
  echo "check-house: source files without an SPDX-License-Identifier line:" >&2
  echo "$unlicensed" >&2
  fail=1
fi

# gtest_discover_tests flattens its PROPERTIES list: ENVIRONMENT "A=1;B=2"
# keeps A and silently turns B and everything after it into junk pairs.
joined_env=$(git grep -nE 'ENVIRONMENT "[^"]*;' -- 'CMakeLists.txt' '*/CMakeLists.txt' '*.cmake' || true)
if [ -n "$joined_env" ]; then
  echo "check-house: several variables in one ENVIRONMENT string (gtest_discover_tests drops all but the first):" >&2
  echo "$joined_env" >&2
  fail=1
fi

if ! sh pbrt_patch/tools/patch_size.sh --check > /dev/null; then
  echo "check-house: the patch size in pbrt_patch/README.md or docs/pbrt.md is stale (above)" >&2
  fail=1
fi

[ "$fail" -eq 0 ] && echo "check-house: ok"
exit "$fail"
