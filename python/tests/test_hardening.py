# SPDX-License-Identifier: Apache-2.0
"""Bad input to the bindings gets an exception, never a crash or a silent
wrong result: the ABI comes from the library, majorant views keep their grid
alive and stay read-only, copies are real copies, integers and paths are
checked before they reach ctypes.

Whatever could crash the interpreter runs in a subprocess, so a crash is a
failed test, not a dead pytest."""
import copy
import ctypes
import os
import pickle
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import pnt
from pnt import _lib


def run_python(code, **env):
    """Runs `code` in a fresh interpreter; returns (returncode, output)."""
    full_env = dict(os.environ)
    full_env.update(env)
    p = subprocess.run([sys.executable, "-c", textwrap.dedent(code)],
                       env=full_env, capture_output=True, text=True,
                       timeout=120)
    return p.returncode, p.stdout + p.stderr


def small_grid(**kw):
    fields = dict(box_min=(0, 0, 0), box_max=(1, 1, 1), resolution=(4, 4, 4),
                  initial_majorant=0.5)
    fields.update(kw)
    return pnt.Grid(**fields)


# ---- case 1: the ABI version is the library's, not its file name's --------

def test_abi_version_comes_from_the_library_not_its_file_name(tmp_path):
    # A build tree: libpnt.so.2 -> libpnt.so.0.3.0 (the file name carries
    # the package version, the SONAME the ABI).
    real = os.path.realpath(pnt.LIBRARY_PATH)
    shutil.copy(real, tmp_path / "libpnt.so.0.3.0")
    os.symlink("libpnt.so.0.3.0", tmp_path / "libpnt.so.2")
    rc, out = run_python("""
        import ctypes
        import numpy as np
        import pnt
        from pnt import _lib
        assert pnt.ABI_VERSION == 2, pnt.ABI_VERSION
        assert ctypes.sizeof(_lib.PassStats) == 80
        g = pnt.Grid(resolution=(4, 4, 4))
        s = g.end_pass_dense(np.ones(64, np.float32),
                             dict(evaluations=10, path_length=2.0,
                                  initial_path_length=1.0))
        assert s.initial_path_fraction == 0.5, s
        print("ok")
        """, PNT_LIBRARY=str(tmp_path / "libpnt.so.2"))
    assert rc == 0 and "ok" in out, out


def test_abi_version_is_the_libraries_own_answer():
    assert _lib.library_abi_version(_lib.lib, _lib.PATH) == pnt.ABI_VERSION
    assert _lib.elf_soname(os.path.realpath(_lib.PATH)) == \
        "libpnt.so.%d" % pnt.ABI_VERSION


def _fake_library(tmp_path, name, source, soname):
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        pytest.skip("needs a C compiler")
    src = tmp_path / (name + ".c")
    src.write_text(source)
    out = tmp_path / name
    subprocess.run([cc, "-shared", "-fPIC", "-Wl,-soname," + soname,
                    str(src), "-o", str(out)], check=True)
    return out


@pytest.mark.parametrize("source, soname, says", [
    # The library answers pnt_abi_version(): 99 beats the file name's 1.
    ("unsigned pnt_abi_version(void) { return 99; }\n", "libpnt.so.99",
     "ABI 99"),
    # No pnt_abi_version (an older library): its SONAME says 7.
    ("int pnt_other(void) { return 0; }\n", "libpnt.so.7", "ABI 7"),
    # pnt_abi_version and SONAME disagree.
    ("unsigned pnt_abi_version(void) { return 1; }\n", "libpnt.so.3",
     "libpnt.so.3"),
])
def test_abi_mismatch_is_refused_with_a_clear_error(tmp_path, source,
                                                     soname, says):
    fake = _fake_library(tmp_path, "libpnt.so.1", source, soname)
    rc, out = run_python("""
        try:
            import pnt
        except ImportError as e:
            print("refused:", e)
        """, PNT_LIBRARY=str(fake))
    assert rc == 0 and "refused:" in out and says in out, out


# ---- case 2: a majorant view keeps the C grid alive ------------------------

def test_majorants_view_keeps_the_grid_alive_after_close():
    rc, out = run_python("""
        import gc
        import pnt
        g = pnt.Grid(resolution=(256, 256, 256), initial_majorant=0.5)
        m = g.majorants
        g.close()
        with pnt.Grid(resolution=(4, 4, 4), initial_majorant=0.25) as h:
            small = h.majorants[1:3]
        del g, h
        gc.collect()
        big = [pnt.Grid(resolution=(256, 256, 256), initial_majorant=9.0)
               for _ in range(2)]                 # reuse freed memory
        assert float(m.min()) == 0.5 == float(m.max()), (m.min(), m.max())
        assert float(small.min()) == 0.25 == float(small.max())
        print("ok")
        """)
    assert rc == 0 and "ok" in out, out


def test_majorants_view_frees_the_grid_with_the_last_view():
    import gc
    import weakref
    g = small_grid()
    owner = weakref.ref(g._owner)
    m = g.majorants
    g.close()
    with pytest.raises(pnt.InvalidArgumentError):
        g.describe()                     # the Grid itself is closed
    assert owner() is not None and float(m[0, 0, 0]) == 0.5
    del m
    gc.collect()
    assert owner() is None               # the C grid went with the view


# ---- case 3: copy.copy / deepcopy / pickle are real copies -----------------

def test_copy_of_a_grid_is_a_real_copy():
    rc, out = run_python("""
        import copy, pickle
        import numpy as np
        import pnt
        g = pnt.Grid(resolution=(4, 4, 4), initial_majorant=0.5)
        g.end_pass_dense(np.full(64, 2.0, np.float32))
        copies = [copy.copy(g), copy.deepcopy(g),
                  pickle.loads(pickle.dumps(g))]
        g.fill(7.0)
        g.close()
        for c in copies:
            assert c.pass_count == 1, c.pass_count
            assert float(c.majorants.min()) > 2.0
            c.close()
        print("ok")
        """)
    assert rc == 0 and "ok" in out, out


def test_copies_do_not_share_the_c_grid():
    g = small_grid()
    c = copy.copy(g)
    assert c._h().value != g._h().value
    assert c.describe() == g.describe()
    c.fill(3.0)
    assert float(g.majorants.max()) == 0.5


# ---- case 19: no silent truncation by ctypes -------------------------------

@pytest.mark.parametrize("resolution", [
    (2**32 + 4, 4, 4), (-1, 4, 4), (4, 2**64, 4), (4.5, 4, 4), ("4", 4, 4)])
def test_out_of_range_resolution_is_refused_not_truncated(resolution):
    with pytest.raises(pnt.InvalidArgumentError):
        small_grid(resolution=resolution)


@pytest.mark.parametrize("counts", [
    dict(evaluations=-1), dict(clamps=2**70), dict(invalid=2**64),
    dict(dropped=1.5), dict(path_length="x")])
def test_out_of_range_counts_are_refused_not_truncated(counts):
    g = small_grid()
    with pytest.raises(pnt.InvalidArgumentError):
        g.end_pass_dense(np.ones(64, np.float32), counts)
    assert g.pass_count == 0              # nothing changed
    s = g.end_pass_dense(np.ones(64, np.float32),
                         dict(evaluations=2**64 - 1, clamps=0))
    assert s.evaluations == 2**64 - 1


@pytest.mark.parametrize("field, value", [
    ("initial_majorant", "x"), ("box_min", (0, 0)), ("box_max", 5)])
def test_bad_descriptor_types_are_refused(field, value):
    with pytest.raises(pnt.InvalidArgumentError):
        small_grid(**{field: value})


def test_paths_with_nul_are_refused_not_truncated(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    g = small_grid()
    g.save("a")
    for call in (lambda: g.save("b\0x"), lambda: pnt.Grid.load("a\0x"),
                 lambda: g.load_majorants("a\0x"),
                 lambda: g.save(b"b\0x")):
        with pytest.raises(pnt.InvalidArgumentError):
            call()
    assert sorted(os.listdir(tmp_path)) == ["a"]   # no `b` written


def test_majorant_view_cannot_be_made_writable(tmp_path):
    g = small_grid()
    m = g.majorants
    for v in (m, m[1:], m.view(), np.asarray(m), m.reshape(-1)):
        with pytest.raises(ValueError):
            v.setflags(write=True)
        with pytest.raises(ValueError):
            v.flags.writeable = True
        with pytest.raises(ValueError):
            v[0] = -1.0
    assert float(m.min()) == 0.5
    g.save(tmp_path / "g.pntgrid")
    assert float(pnt.Grid.load(tmp_path / "g.pntgrid").majorants.min()) == 0.5
