# SPDX-License-Identifier: Apache-2.0
"""pbrt_patch's outside-CI tools, checked without pbrt-v4: verify.py's
interpreter message and build arguments, generate.sh's output folder.
usage: test_pbrt_patch_tools.py PNT_SOURCE_DIR PNT_PBRT_VOLUME [unittest args]"""
import os
import runpy
import stat
import subprocess
import sys
import tempfile
import unittest

SRC, VOLUME = sys.argv[1], sys.argv[2]
TOOLS = os.path.join(SRC, "pbrt_patch", "tools")
SCENES = os.path.join(SRC, "pbrt_patch", "scenes")
VERIFY = os.path.join(TOOLS, "verify.py")
sys.path.insert(0, TOOLS)
import verify  # noqa: E402  (imports without numpy)


def fake_build(folder, tools=("pbrt", "imgtool")):
    os.makedirs(folder, exist_ok=True)
    for t in tools:
        path = os.path.join(folder, t)
        with open(path, "w") as f:
            f.write("#!/bin/sh\nexit 0\n")
        os.chmod(path, stat.S_IRWXU)
    return folder


class PbrtPatchTools(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def run_verify(self, *args, hide_numpy=False):
        """verify.py under this interpreter; numpy made unimportable when
        hide_numpy (sys.modules entry None: import raises ImportError)."""
        code = ("import runpy, sys\n"
                + ("sys.modules['numpy'] = None\n" if hide_numpy else "")
                + "sys.argv = %r\nrunpy.run_path(%r, run_name='__main__')\n" % (
                    [VERIFY, *args], VERIFY))
        return subprocess.run([sys.executable, "-c", code], capture_output=True,
                              text=True)

    def test_missing_numpy_names_the_running_interpreter_and_the_fix(self):
        b = fake_build(os.path.join(self.dir, "b"))
        data = os.path.join(self.dir, "data")
        subprocess.run(["sh", os.path.join(SCENES, "generate.sh"), VOLUME, data],
                       check=True, capture_output=True)
        p = self.run_verify("--stock", b, "--patched", b, "--data", data,
                            "--out", os.path.join(self.dir, "out"), hide_numpy=True)
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assertIn("this interpreter cannot import it: " + sys.executable, p.stderr)
        self.assertIn(sys.executable + " -m pip install numpy", p.stderr)
        self.assertIn("/usr/bin/python3", p.stderr)

    def test_stock_and_patched_take_a_build_folder_or_the_pbrt_executable(self):
        b = fake_build(os.path.join(self.dir, "build"))
        want = (os.path.join(b, "pbrt"), os.path.join(b, "imgtool"))
        self.assertEqual(verify.pbrt_tools(b), want)
        self.assertEqual(verify.pbrt_tools(os.path.join(b, "pbrt")), want)
        lone = fake_build(os.path.join(self.dir, "lone"), ("pbrt",))
        for bad in (lone, os.path.join(lone, "pbrt"), os.path.join(self.dir, "none")):
            with self.assertRaises(ValueError):
                verify.pbrt_tools(bad)
        p = self.run_verify("--help")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("pbrt executable", p.stdout)
        p = self.run_verify("--stock", lone, "--patched", b,
                            "--out", os.path.join(self.dir, "out"))
        self.assertEqual(p.returncode, 2)
        self.assertIn("--stock %s: no imgtool executable" % lone, p.stderr)

    def test_generate_writes_only_under_its_output_folder(self):
        before = sorted(os.listdir(SCENES))
        out = os.path.join(self.dir, "gen")
        p = subprocess.run(["sh", os.path.join(SCENES, "generate.sh"), VOLUME, out],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(sorted(os.listdir(SCENES)), before)
        for f in ("uniformgrid-medium.pbrt", "uniformgrid-medium-progressive.pbrt",
                  "density.nvdb", "nanovdb.pbrt"):
            self.assertTrue(os.path.isfile(os.path.join(out, f)), f)
        p = subprocess.run(["sh", os.path.join(SCENES, "generate.sh"), VOLUME],
                           capture_output=True, text=True)
        self.assertNotEqual(p.returncode, 0)

    def test_verify_finds_generated_data_in_data_or_says_how_to_make_it(self):
        b = fake_build(os.path.join(self.dir, "b"))
        out = os.path.join(self.dir, "out")
        p = self.run_verify("--stock", b, "--patched", b, "--out", out,
                            hide_numpy=True)
        self.assertEqual(p.returncode, 1)
        self.assertIn("scenes/generate.sh path/to/pnt_pbrt_volume " +
                      os.path.join(out, "data"), p.stderr)
        subprocess.run(["sh", os.path.join(SCENES, "generate.sh"), VOLUME,
                        os.path.join(out, "data")], check=True, capture_output=True)
        p = self.run_verify("--stock", b, "--patched", b, "--out", out,
                            hide_numpy=True)
        self.assertNotIn("generate.sh", p.stderr)  # got past the data check
        self.assertTrue(os.path.isfile(os.path.join(out, "scenes", "density.nvdb")))


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:])
