# SPDX-License-Identifier: Apache-2.0
"""scripts/house_limits.py (the function limits of check-house.sh) on made-up
lizard warnings: a function past a limit without an entry fails, one within
its entry passes, one past its entry fails, a stale entry fails, a wrong
entry count fails, and a malformed allowlist is refused. Without the check
the exceptions could grow or linger unseen.
Usage: test_house_limits.py <repository root>"""
import os
import subprocess
import sys
import tempfile

ROOT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
SCRIPT = os.path.join(ROOT, "scripts", "house_limits.py")


def warning(path, name, params, length):
    return ("%s:1: warning: %s has 10 NLOC, 2 CCN, 99 token, %d PARAM, %d length, 0 ND\n"
            % (path, name, params, length))


def run(allowlist_text, expected, warnings):
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        f.write(allowlist_text)
        path = f.name
    try:
        p = subprocess.run([sys.executable, SCRIPT, path, str(expected), "100", "8"],
                           input="".join(warnings), capture_output=True, text=True)
        return p.returncode, p.stderr
    finally:
        os.unlink(path)


def expect(case, got, rc, needle=None, absent=None):
    code, err = got
    if code != rc or (needle and needle not in err) or (absent and absent in err):
        sys.exit("house_limits %s: exit %d (want %d), stderr:\n%s" % (case, code, rc, err))


ENTRY = "params a/k.cl kernel 12 eleven buffers and a struct\n"
KERNEL12 = warning("a/k.cl", "kernel", 12, 50)

expect("within its entry", run(ENTRY, 1, [KERNEL12]), 0)
expect("a short function is not a violation", run(ENTRY, 1, [KERNEL12, warning("b.c", "f", 8, 100)]), 0)
expect("not listed", run(ENTRY, 1, [KERNEL12, warning("b.c", "f", 9, 10)]), 1,
       "b.c: f has 9 parameters (limit 8)")
expect("too long", run(ENTRY, 1, [KERNEL12, warning("b.py", "g", 2, 101)]), 1,
       "b.py: g has 101 lines (limit 100)")
expect("past its entry", run(ENTRY, 1, [warning("a/k.cl", "kernel", 13, 50)]), 1,
       "allowlisted up to 12", absent="no longer passes")  # still needed, not stale
expect("stale entry", run(ENTRY, 1, []), 1, "no longer passes the params limit")
expect("count", run(ENTRY, 2, [KERNEL12]), 1, "has 1 entries, check-house.sh expects 2")
expect("malformed", run("params a/k.cl kernel twelve no number\n", 1, [KERNEL12]), 1,
       "want '<params|length>")
expect("the repository's own list parses",
       run(open(os.path.join(ROOT, "scripts", "house-allowlist.txt")).read(), 0, []), 1,
       "no longer passes")
print("house_limits: ok")
