# SPDX-License-Identifier: Apache-2.0
"""Loads libpnt.so and declares the C functions the package calls (ctypes).

The shared library is the one this package's build installed into
``pnt/_core/lib`` (``pip install ./python``). ``PNT_LIBRARY`` may name
another libpnt.so (e.g. a developer's build tree). The ABI version, which
selects the struct layouts in :mod:`pnt._structs`, is the library's own
answer (pnt_abi_version(); a library older than that function: its ELF
SONAME libpnt.so.N), never the file name: a build tree's libpnt.so.2 points
at libpnt.so.0.3.0 (the package version). An ABI these bindings have no
layouts for, or a library whose two answers disagree, is refused at import
(ImportError), before any struct crosses the boundary.
"""
import ctypes
import glob
import os
import re
import struct

from . import _structs as S

_HERE = os.path.dirname(os.path.abspath(__file__))


def _find_library():
    env = os.environ.get("PNT_LIBRARY")
    if env:
        return env
    hits = sorted(glob.glob(os.path.join(_HERE, "_core", "lib*", "libpnt.so.*")),
                  key=len)
    if not hits:
        raise ImportError("pnt: libpnt.so not found under %s/_core; install "
                          "the package with `pip install ./python`" % _HERE)
    return hits[0]


def elf_soname(path):
    """DT_SONAME of an ELF shared library, or None (not ELF, no SONAME)."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        return None
    if len(data) < 64 or data[:4] != b"\x7fELF" or data[4] not in (1, 2) \
            or data[5] not in (1, 2):
        return None
    wide, end = data[4] == 2, "<" if data[5] == 1 else ">"
    try:
        if wide:
            phoff, = struct.unpack_from(end + "Q", data, 32)
            phentsize, phnum = struct.unpack_from(end + "HH", data, 54)
        else:
            phoff, = struct.unpack_from(end + "I", data, 28)
            phentsize, phnum = struct.unpack_from(end + "HH", data, 42)
        loads, dynamic = [], None
        for i in range(phnum):
            at = phoff + i * phentsize
            if wide:
                p_type, _, off, vaddr, _, filesz = struct.unpack_from(
                    end + "IIQQQQ", data, at)
            else:
                p_type, off, vaddr, _, filesz = struct.unpack_from(
                    end + "IIIII", data, at)
            if p_type == 1:                      # PT_LOAD
                loads.append((vaddr, off, filesz))
            elif p_type == 2:                    # PT_DYNAMIC
                dynamic = (off, filesz)
        if dynamic is None:
            return None
        entry = end + ("qQ" if wide else "iI")
        size = struct.calcsize(entry)
        strtab = soname = None
        for at in range(dynamic[0], dynamic[0] + dynamic[1], size):
            tag, value = struct.unpack_from(entry, data, at)
            if tag == 0:                         # DT_NULL
                break
            if tag == 5:                         # DT_STRTAB (an address)
                strtab = value
            elif tag == 14:                      # DT_SONAME (strtab offset)
                soname = value
        if strtab is None or soname is None:
            return None
        for vaddr, off, filesz in loads:
            if vaddr <= strtab < vaddr + filesz:
                start = strtab - vaddr + off + soname
                return data[start:data.index(b"\0", start)].decode()
    except (struct.error, ValueError, UnicodeDecodeError):
        return None
    return None


def library_abi_version(library, path):
    """The ABI of a loaded libpnt (module docstring); ImportError when it
    cannot tell or its answers disagree."""
    soname = elf_soname(path)
    match = re.fullmatch(r"libpnt\.so\.(\d+)", soname or "")
    from_soname = int(match.group(1)) if match else None
    if hasattr(library, "pnt_abi_version"):
        library.pnt_abi_version.restype = ctypes.c_uint
        library.pnt_abi_version.argtypes = []
        version = int(library.pnt_abi_version())
        if from_soname is not None and from_soname != version:
            raise ImportError("pnt: %s says pnt_abi_version() = %d but its "
                              "SONAME is %s; refusing a mismatched library"
                              % (path, version, soname))
        return version
    if from_soname is None:
        raise ImportError("pnt: cannot tell the ABI of %s (no "
                          "pnt_abi_version(), SONAME %r)" % (path, soname))
    return from_soname


PATH = _find_library()
lib = ctypes.CDLL(PATH)
ABI_VERSION = library_abi_version(lib, PATH)
if ABI_VERSION not in S.KNOWN_ABIS:
    raise ImportError("pnt: %s is ABI %d; these bindings know ABI %s only "
                      "(install the matching pnt package, or point "
                      "PNT_LIBRARY at a matching libpnt.so)"
                      % (PATH, ABI_VERSION,
                         " and ".join(map(str, S.KNOWN_ABIS))))
GridDesc, GridSummary, RecorderCounts, PassStats = S.layouts(ABI_VERSION)

_c = ctypes
_grid_p = _c.c_void_p
_signatures = {
    "pnt_version_string": (_c.c_char_p, []),
    "pnt_version_number": (_c.c_uint, []),
    "pnt_status_string": (_c.c_char_p, [_c.c_int]),
    "pnt_last_error_message": (_c.c_char_p, []),
    "pnt_clear_last_error": (None, []),
    "pnt_grid_desc_init": (None, [_c.POINTER(GridDesc)]),
    "pnt_grid_desc_validate": (_c.c_int, [_c.POINTER(GridDesc)]),
    "pnt_grid_create": (_c.c_int, [_c.POINTER(GridDesc), _c.POINTER(_grid_p)]),
    "pnt_grid_destroy": (None, [_grid_p]),
    "pnt_grid_get_desc": (None, [_grid_p, _c.POINTER(GridDesc)]),
    "pnt_grid_cell_count": (_c.c_uint32, [_grid_p]),
    "pnt_grid_pass_count": (_c.c_uint64, [_grid_p]),
    "pnt_grid_majorants": (_c.POINTER(_c.c_float), [_grid_p]),
    "pnt_grid_set_majorants": (_c.c_int, [_grid_p, _c.c_void_p, _c.c_uint64]),
    "pnt_grid_fill": (_c.c_int, [_grid_p, _c.c_float]),
    "pnt_grid_summarize": (None, [_grid_p, _c.POINTER(GridSummary)]),
    "pnt_grid_end_pass_dense": (_c.c_int, [_grid_p, _c.c_void_p, _c.c_uint64,
                                           _c.POINTER(RecorderCounts),
                                           _c.POINTER(PassStats)]),
    "pnt_grid_save": (_c.c_int, [_grid_p, _c.c_char_p]),
    "pnt_grid_load": (_c.c_int, [_c.c_char_p, _c.POINTER(_grid_p)]),
    "pnt_grid_load_majorants": (_c.c_int, [_grid_p, _c.c_char_p]),
    "pnt_grid_serialized_size": (_c.c_uint64, [_grid_p]),
    "pnt_grid_serialize": (_c.c_int, [_grid_p, _c.c_void_p, _c.c_uint64,
                                      _c.POINTER(_c.c_uint64)]),
    "pnt_grid_deserialize": (_c.c_int, [_c.c_void_p, _c.c_uint64,
                                        _c.POINTER(_grid_p)]),
}
for _name, (_res, _args) in _signatures.items():
    _fn = getattr(lib, _name)
    _fn.restype = _res
    _fn.argtypes = _args

# Optional (ABI 1): the grid's initial majorant.
HAS_INITIAL_MAJORANT = hasattr(lib, "pnt_grid_initial_majorant")
if HAS_INITIAL_MAJORANT:
    lib.pnt_grid_initial_majorant.restype = _c.c_float
    lib.pnt_grid_initial_majorant.argtypes = [_grid_p]

# Optional (ABI 1, additive): the learned control of residual ratio tracking.
HAS_CONTROL = hasattr(lib, "pnt_grid_enable_control")
if HAS_CONTROL:
    for _name, (_res, _args) in {
        "pnt_grid_enable_control": (_c.c_int, [_grid_p]),
        "pnt_grid_has_control": (_c.c_int, [_grid_p]),
        "pnt_grid_controls": (_c.POINTER(_c.c_float), [_grid_p]),
        "pnt_grid_floors": (_c.POINTER(_c.c_float), [_grid_p]),
        "pnt_grid_residual_majorant": (_c.c_float, [_grid_p, _c.c_uint32]),
        "pnt_grid_end_pass_dense_control": (
            _c.c_int, [_grid_p, _c.c_void_p, _c.c_void_p, _c.c_void_p, _c.c_void_p,
                       _c.c_void_p, _c.c_void_p, _c.c_uint64,
                       _c.POINTER(RecorderCounts), _c.POINTER(PassStats)]),
    }.items():
        _fn = getattr(lib, _name)
        _fn.restype = _res
        _fn.argtypes = _args
