#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The house rules a machine can check (docs/architecture.md):
#   - no function in lib/ or adapters/ longer than 100 lines (lizard, from
#     the pinned virtual environment of scripts/setup-python.sh);
#   - no adapter keeps an error channel of its own (one channel: the core's
#     pnt_set_error / pnt_last_error_message);
#   - every public header lives under a pnt/ include folder;
#   - every source file carries an SPDX-License-Identifier line (LICENSE);
#   - pbrt_patch/README.md states the patch's size (git apply --numstat).
# (That every public header compiles alone is the tests/headers target.)
# Usage: scripts/check-house.sh
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${PNT_VENV:-build/venv}
fail=0

if ! "$venv/bin/lizard" lib adapters -l c -l cpp -C 100000 -a 1000 -L 100 -w; then
  echo "check-house: functions over 100 lines (above); split them" >&2
  fail=1
fi

channels=$(git grep -nE '_last_error(_message)?\s*\(' -- lib adapters include |
           grep -vE 'pnt_last_error_message|pnt_clear_last_error' || true)
if [ -n "$channels" ]; then
  echo "check-house: an error channel beside the core's:" >&2
  echo "$channels" >&2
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

if ! sh pbrt_patch/tools/patch_size.sh --check > /dev/null; then
  echo "check-house: the patch size in pbrt_patch/README.md or docs/pbrt.md is stale (above)" >&2
  fail=1
fi

[ "$fail" -eq 0 ] && echo "check-house: ok"
exit "$fail"
