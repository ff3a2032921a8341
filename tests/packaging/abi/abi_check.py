#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""ABI check of libpnt.so against the record pnt-abi-<PNT_ABI_VERSION>.txt.

The record lists, for one ABI version: the SONAME, every exported symbol
(nm -D) and the layout of every public struct and enum (abi_layout.c).
The check fails when
  - a recorded symbol disappeared, or a recorded size/offset/value changed
    (an ABI break: bump PNT_ABI_VERSION in pnt_common.h and SOVERSION in
    lib/CMakeLists.txt, then record the new ABI in pnt-abi-<new>.txt);
  - something new is not recorded yet (compatible, but an unrecorded symbol
    is unprotected: record it with `cmake --build B --target pnt_abi_record`);
  - the SONAME is not libpnt.so.<PNT_ABI_VERSION>;
  - a PNT_API function declared in include/pnt is not exported, an exported
    symbol is not declared there, or a public struct/enum of the headers is
    missing from abi_layout.c.
--write rewrites the record of the current ABI version instead of checking.
"""
import argparse
import os
import re
import subprocess
import sys


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def abi_version(headers):
    text = open(os.path.join(headers, "pnt_common.h")).read()
    m = re.search(r"^#define PNT_ABI_VERSION (\d+)", text, re.M)
    if not m:
        sys.exit("abi_check: no PNT_ABI_VERSION in pnt_common.h")
    return int(m.group(1))


def header_facts(headers):
    """PNT_API function names and public (non-opaque) struct/enum names."""
    functions, types = set(), set()
    for name in sorted(os.listdir(headers)):
        if not name.endswith(".h"):
            continue
        text = open(os.path.join(headers, name)).read()
        text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
        functions |= set(re.findall(r"PNT_API\s[^;{}]*?\b(pnt_\w+)\s*\(", text))
        types |= set(re.findall(r"typedef\s+(?:struct|enum)\s+(pnt_\w+)\s*\{", text))
    return functions, types


def current_facts(args):
    facts = set()
    dyn = run([args.readelf, "-d", args.library])
    m = re.search(r"\(SONAME\).*\[(.*)\]", dyn)
    facts.add("soname " + (m.group(1) if m else "<none>"))
    for line in run([args.nm, "-D", "--defined-only", args.library]).splitlines():
        parts = line.split()
        if len(parts) < 3 or parts[1] == "A":  # 'A': the version node PNT_<ABI>
            continue
        facts.add("symbol %s %s" % (parts[2].split("@")[0], parts[1]))
    for line in run([args.layout_tool]).splitlines():
        if line.strip() and not line.startswith("abi_version"):
            facts.add(line.strip())
    return facts


def read_record(path):
    with open(path) as f:
        return {l.strip() for l in f if l.strip() and not l.startswith("#")}


def key(fact):
    """What a fact is about (its value may change): 'symbol pnt_x', ..."""
    parts = fact.split()
    return " ".join(parts[:2]) if parts[0] != "soname" else "soname"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for opt in ("library", "layout-tool", "headers", "records", "nm", "readelf"):
        ap.add_argument("--" + opt, required=True)
    ap.add_argument("--write", action="store_true")
    args = ap.parse_args()

    version = abi_version(args.headers)
    record_path = os.path.join(args.records, "pnt-abi-%d.txt" % version)
    facts = current_facts(args)
    errors = []

    want_soname = "soname libpnt.so.%d" % version
    if want_soname not in facts:
        errors.append("SONAME is not libpnt.so.%d (PNT_ABI_VERSION and SOVERSION disagree)" % version)

    functions, types = header_facts(args.headers)
    exported = {f.split()[1] for f in facts if f.startswith("symbol ")}
    laid_out = {f.split()[1] for f in facts if f.startswith("struct ")}
    for f in sorted(functions - exported):
        errors.append("declared PNT_API but not exported: %s" % f)
    for f in sorted(exported - functions):
        errors.append("exported but not declared in include/pnt: %s" % f)
    for t in sorted(types - laid_out):
        errors.append("public type %s missing from abi_layout.c" % t)

    if args.write:
        if errors:
            print("\n".join("abi_check: " + e for e in errors), file=sys.stderr)
            return 1
        with open(record_path, "w") as f:
            f.write("# pnt ABI record, PNT_ABI_VERSION %d: SONAME, exported symbols\n"
                    "# (nm -D), public struct layouts and enum values (abi_layout.c).\n"
                    "# Written by `cmake --build <build> --target pnt_abi_record`;\n"
                    "# checked by the abi_check test. Never edit an old version's file.\n"
                    % version)
            for fact in sorted(facts):
                f.write(fact + "\n")
        print("abi_check: wrote %s (%d facts)" % (record_path, len(facts)))
        return 0

    if not os.path.exists(record_path):
        errors.append("no record %s: after bumping PNT_ABI_VERSION, record the new ABI "
                      "with the pnt_abi_record target" % record_path)
        recorded = set()
    else:
        recorded = read_record(record_path)
    now_by_key = {key(f): f for f in facts}
    rec_by_key = {key(f): f for f in recorded}
    breaks, additions = [], []
    for k, fact in sorted(rec_by_key.items()):
        if k not in now_by_key:
            breaks.append("gone: " + fact)
        elif now_by_key[k] != fact:
            breaks.append("changed: %s -> %s" % (fact, now_by_key[k]))
    if recorded:
        for k, fact in sorted(now_by_key.items()):
            if k not in rec_by_key:
                additions.append("new: " + fact)

    for b in breaks:
        errors.append("ABI BREAK without a PNT_ABI_VERSION bump, " + b)
    for a in additions:
        errors.append("compatible but not recorded (run the pnt_abi_record target), " + a)
    if errors:
        print("\n".join("abi_check: " + e for e in errors), file=sys.stderr)
        return 1
    n_sym = sum(1 for f in facts if f.startswith("symbol "))
    n_struct = sum(1 for f in facts if f.startswith("struct "))
    print("abi_check: ABI %d matches %s: %d symbols, %d types"
          % (version, os.path.basename(record_path), n_sym, n_struct))
    return 0


if __name__ == "__main__":
    sys.exit(main())
