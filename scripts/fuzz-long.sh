#!/usr/bin/env bash
# The long fuzz run (issue 6): every target for SECONDS each (default 3600,
# i.e. 1 hour per target), one after the other, in build/fuzz-long, keeping
# the grown corpus there between runs. Prints executions and coverage per
# target; a crash input lands in build/fuzz-long/artifacts/<target>/ (make it a
# regression: copy it to tests/fuzz/regressions/<target>/).
#   scripts/fuzz-long.sh            # 1 h per target
#   scripts/fuzz-long.sh 1200       # 20 min per target
#   FUZZ_TARGETS=deserialize scripts/fuzz-long.sh 600
# To shrink the grown corpus afterwards:
#   build/fuzz-long/fuzz_<t> -merge=1 <new dir> build/fuzz-long/corpus/<t>
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
export FUZZ_SECONDS=${1:-3600}
export FUZZ_BUILD=${FUZZ_BUILD:-$root/build/fuzz-long}
exec "$root/scripts/fuzz-short.sh"
