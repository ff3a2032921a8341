#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The patch's size, counted by git itself (no pbrt-v4 checkout needed):
#   patch_size.sh [PATCH]          prints "N changed lines (A added, R removed) in F pbrt-v4 files"
#   patch_size.sh --check [PATCH]  exits 1 when pbrt_patch/README.md's "Size:" line or
#                                  docs/pbrt.md's first sentence states another figure
# PATCH defaults to pbrt_patch/pbrt-v4-5f7a606-pnt.patch beside this script.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
check=0
if [ "${1:-}" = "--check" ]; then check=1; shift; fi
patch=$(cd "$(dirname "${1:-$here/pbrt-v4-5f7a606-pnt.patch}")" && pwd)/$(basename "${1:-pbrt-v4-5f7a606-pnt.patch}")
# --numstat: "added removed path" per file; it reads the patch only. Run
# from /: inside a git work tree's subfolder, git apply skips the paths
# outside that folder (here: all of them) and would count 0.
stat=$(cd / && git apply --numstat "$patch")
set -- $(printf '%s\n' "$stat" | awk '{a += $1; r += $2; f++} END {print a + r, a, r, f}')
figure="$1 changed lines ($2 added, $3 removed) in $4 pbrt-v4 files"
if [ "$check" -eq 0 ]; then
  echo "$figure"
  exit 0
fi
fail=0
readme=$here/README.md
if ! grep -qF "Size: $figure" "$readme"; then
  echo "patch_size: $readme does not say \"Size: $figure\" (git apply --numstat):" >&2
  grep -n "Size:" "$readme" >&2 || echo "  (no Size: line)" >&2
  fail=1
fi
doc=$here/../docs/pbrt.md
if [ -f "$doc" ] && ! grep -qF "patch ($1 changed lines: $2 added, $3 removed)" "$doc"; then
  echo "patch_size: $doc does not say \"patch ($1 changed lines: $2 added, $3 removed)\":" >&2
  grep -n "small patch" "$doc" >&2 || echo "  (no \"small patch\" line)" >&2
  fail=1
fi
[ "$fail" -eq 0 ] && echo "patch_size: README.md and docs/pbrt.md match the patch: $figure"
exit "$fail"
