# SPDX-License-Identifier: Apache-2.0
"""The function limits of scripts/check-house.sh against its allowlist.

Reads lizard's -w warnings on stdin ("file:line: warning: NAME has N NLOC,
C CCN, T token, P PARAM, L length, ..."). A function past the line limit or
the parameter limit fails unless scripts/house-allowlist.txt lists it for
that rule with a value it does not exceed. An entry no function needs any
more fails too (the list only shrinks by being edited), and so does a list
whose size is not the expected count.
Usage: house_limits.py ALLOWLIST EXPECTED_ENTRIES MAX_LINES MAX_PARAMS < warnings
"""
import re
import sys

WARNING = re.compile(r"^(?P<file>[^:]+):\d+: warning: (?P<name>.+) has \d+ NLOC, \d+ CCN, "
                     r"\d+ token, (?P<params>\d+) PARAM, (?P<length>\d+) length")


def read_allowlist(path):
    entries = {}
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            fields = line.split(None, 4)
            if len(fields) < 5 or fields[0] not in ("params", "length") \
                    or not fields[3].isdigit():
                sys.exit("check-house: %s:%d: want '<params|length> <file> <function> "
                         "<max> <reason>'" % (path, number))
            entries[(fields[0], fields[1], fields[2])] = int(fields[3])
    return entries


def main():
    allowlist, expected = sys.argv[1], int(sys.argv[2])
    limits = {"length": int(sys.argv[3]), "params": int(sys.argv[4])}
    entries = read_allowlist(allowlist)
    used, errors = set(), []
    for line in sys.stdin:
        m = WARNING.match(line.strip())
        if not m:
            continue
        values = {"length": int(m.group("length")), "params": int(m.group("params"))}
        for rule, value in values.items():
            if value <= limits[rule]:
                continue
            key = (rule, m.group("file"), m.group("name"))
            if key in entries:
                used.add(key)  # needed, even when the value is past it
                if value <= entries[key]:
                    continue
            what = "lines" if rule == "length" else "parameters"
            errors.append("%s: %s has %d %s (limit %d%s)" % (
                m.group("file"), m.group("name"), value, what, limits[rule],
                ", allowlisted up to %d" % entries[key] if key in entries else ""))
    for key in sorted(set(entries) - used):
        errors.append("%s: %s no longer passes the %s limit: remove its entry from %s" % (
            key[1], key[2], key[0], allowlist))
    if len(entries) != expected:
        errors.append("%s has %d entries, check-house.sh expects %d: a new exception is a "
                      "reviewed change of PNT_HOUSE_ALLOWED" % (allowlist, len(entries), expected))
    for e in errors:
        print("check-house: " + e, file=sys.stderr)
    if errors:
        print("check-house: split the functions, pass a struct, or (with a reason) list "
              "them in %s" % allowlist, file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
