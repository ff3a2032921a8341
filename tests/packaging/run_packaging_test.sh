#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the built tree into a scratch prefix and builds two external
# consumers against the INSTALLED files only:
#   1. a CMake project using find_package(pnt CONFIG), linked shared
#      (pnt::pnt) and static (PNT_USE_STATIC_LIBS=ON);
#   2. a plain C11 compile: cc consumer.c $(pkg-config --cflags --libs pnt).
# Also checks the shared library: SONAME libpnt.so.<ABI>, only pnt_* exported.
# Usage: run_packaging_test.sh BUILD_DIR WORK_DIR CMAKE CC GENERATOR [CONFIG]
set -euo pipefail
build_dir=$1 work=$2 cmake=$3 cc=$4 generator=$5 config=${6:-}
here=$(cd "$(dirname "$0")" && pwd)
src="$here/consumer"
prefix="$work/prefix"

fail() { echo "packaging test FAILED: $*" >&2; exit 1; }
step() { echo "== $*"; }

rm -rf "$work"
mkdir -p "$work"
step "install into $prefix"
"$cmake" --install "$build_dir" --prefix "$prefix" ${config:+--config "$config"} \
  > "$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }

for f in include/pnt/pnt.h include/pnt/pnt_common.h; do
  [ -f "$prefix/$f" ] || fail "missing $f"
done
pcfile=$(find "$prefix" -name pnt.pc -path '*pkgconfig*' | head -n1)
[ -n "$pcfile" ] || fail "no pnt.pc installed"
cfgfile=$(find "$prefix" -name pntConfig.cmake | head -n1)
[ -n "$cfgfile" ] || fail "no pntConfig.cmake installed"
libdir=$(dirname "$(dirname "$pcfile")")
[ -f "$libdir/libpnt.a" ] || fail "no libpnt.a in $libdir"

step "shared library in $libdir"
abi=$(sed -n 's/^#define PNT_ABI_VERSION \([0-9]*\).*/\1/p' "$prefix/include/pnt/pnt_common.h")
so="$libdir/libpnt.so.$abi"
[ -e "$so" ] || fail "no $so"
[ -L "$libdir/libpnt.so" ] || fail "no libpnt.so development symlink"
soname=$(readelf -d "$so" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
[ "$soname" = "libpnt.so.$abi" ] || fail "SONAME is '$soname', want libpnt.so.$abi"
# Defined dynamic symbols; the version node PNT_<ABI> shows as an absolute 'A'.
exported=$(nm -D --defined-only "$so" | awk '$2 != "A" {print $3}' | sed 's/@.*//')
[ -n "$exported" ] || fail "nothing exported"
leaked=$(printf '%s\n' "$exported" | grep -v '^pnt_' || true)
[ -z "$leaked" ] || fail "non-pnt_ symbols exported: $(echo $leaked)"
echo "SONAME $soname, $(printf '%s\n' "$exported" | wc -l) symbols, all pnt_*"

# An rpath-free loader path: the consumers must find the installed library.
export LD_LIBRARY_PATH="$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"

for mode in shared static; do
  step "CMake consumer, find_package(pnt CONFIG), $mode"
  b="$work/cmake-$mode"
  static=OFF; [ $mode = static ] && static=ON
  "$cmake" -S "$src" -B "$b" -G "$generator" -DCMAKE_C_COMPILER="$cc" \
    -DCMAKE_PREFIX_PATH="$prefix" -DPNT_USE_STATIC_LIBS=$static \
    -DCMAKE_BUILD_TYPE=Release > "$b.log" 2>&1 || { cat "$b.log"; fail "configure ($mode)"; }
  grep -q "pnt .* from $prefix" "$b.log" || { cat "$b.log"; fail "pnt not found in the prefix"; }
  "$cmake" --build "$b" >> "$b.log" 2>&1 || { cat "$b.log"; fail "build ($mode)"; }
  needed=$(readelf -d "$b/consumer" | grep NEEDED || true)
  if [ $mode = shared ]; then
    echo "$needed" | grep -q "libpnt.so.$abi" || fail "shared consumer does not need libpnt.so.$abi"
  else
    ! echo "$needed" | grep -q libpnt || fail "static consumer needs libpnt.so"
  fi
  "$b/consumer" || fail "CMake consumer ($mode) failed"
done

step "pkg-config consumer: cc \$(pkg-config --cflags --libs pnt)"
export PKG_CONFIG_PATH="$(dirname "$pcfile")"
[ "$(pkg-config --variable=libdir pnt)" -ef "$libdir" ] || fail "pnt.pc libdir wrong: $(pkg-config --variable=libdir pnt)"
# shellcheck disable=SC2046
"$cc" -std=c11 -Wall -Wextra -Werror -pedantic-errors -o "$work/pc-consumer" \
  "$src/consumer.c" $(pkg-config --cflags --libs pnt) || fail "pkg-config compile"
"$work/pc-consumer" || fail "pkg-config consumer failed"
# shellcheck disable=SC2046
"$cc" -std=c11 -o "$work/pc-consumer-static" "$src/consumer.c" \
  $(pkg-config --cflags pnt) "$libdir/libpnt.a" $(pkg-config --static --libs-only-l pnt | sed 's/-lpnt//') \
  || fail "pkg-config static compile"
"$work/pc-consumer-static" || fail "pkg-config static consumer failed"

echo "packaging test passed"
