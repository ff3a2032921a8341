# SPDX-License-Identifier: Apache-2.0
"""The Python helpers' tracking constants (pnt.kernel_spec, used by the
Dr.Jit code in pnt.mitsuba) equal the kernel header's
(adapters/kernel/include/pnt/pnt_kernel.h): the estimator, mode,
free-flight and medium lists in order, the residual control and adaptive
floor defaults. Parsed from the header text, so it needs no compiler and
no Mitsuba; a changed constant on either side fails here."""
import importlib.util
import os
import re

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
HEADER = os.path.join(HERE, "..", "..", "adapters", "kernel", "include", "pnt",
                      "pnt_kernel.h")


def _load_spec():
    """pnt/kernel_spec.py by path: no libpnt.so needed to check constants."""
    path = os.path.join(HERE, "..", "pnt", "kernel_spec.py")
    spec = importlib.util.spec_from_file_location("pnt_kernel_spec_under_test", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


kernel_spec = _load_spec()


def _header():
    if not os.path.exists(HEADER):
        pytest.skip("kernel header not in this checkout")
    with open(HEADER) as f:
        return f.read()


def x_list(text, macro):
    """The names of X(ID, "name") entries of #define macro(X) ..."""
    m = re.search(r"#define %s\(X\)((?:[^\n]*\\\n)*[^\n]*)" % macro, text)
    assert m, "no %s list in the kernel header" % macro
    return tuple(re.findall(r'X\(\s*\w+\s*,\s*"([^"]*)"\s*\)', m.group(1)))


def float_define(text, name):
    m = re.search(r"#define %s\s+([0-9.eE+-]+)f?\b" % name, text)
    assert m, "no %s in the kernel header" % name
    return float(m.group(1).rstrip("f"))


@pytest.mark.parametrize("macro,value", [
    ("PNT_K_ESTIMATORS", kernel_spec.ESTIMATORS),
    ("PNT_K_MODES", kernel_spec.MODES),
    ("PNT_K_FREE_FLIGHTS", kernel_spec.FREE_FLIGHTS),
    ("PNT_K_MEDIA", kernel_spec.MEDIA),
])
def test_lists_equal_the_kernel_headers(macro, value):
    assert x_list(_header(), macro) == value


@pytest.mark.parametrize("name,value", [
    ("PNT_K_RESIDUAL_CONTROL", kernel_spec.RESIDUAL_CONTROL),
    ("PNT_K_ADAPTIVE_FLOOR", kernel_spec.ADAPTIVE_FLOOR),
])
def test_defaults_equal_the_kernel_headers(name, value):
    assert float_define(_header(), name) == value


def test_sanitising_rule_is_the_kernel_headers():
    text = _header()
    body = re.search(r"pnt_k_sanitize\(float raw, float majorant\) \{(.*?)\n\}", text, re.S)
    assert body
    assert "d.value = %.1ff;" % kernel_spec.INVALID_DENSITY in body.group(1)
    assert "d.value = majorant;" in body.group(1)


def test_parser_sees_a_changed_entry():
    """Negative control: the parser reads the list, not a fixed answer."""
    text = _header().replace('X(RESIDUAL_RATIO, "residual-ratio")',
                             'X(RESIDUAL_RATIO, "residual")')
    assert x_list(text, "PNT_K_ESTIMATORS") != kernel_spec.ESTIMATORS
    text = _header().replace("#define PNT_K_RESIDUAL_CONTROL 0.5f",
                             "#define PNT_K_RESIDUAL_CONTROL 0.25f")
    assert float_define(text, "PNT_K_RESIDUAL_CONTROL") != kernel_spec.RESIDUAL_CONTROL
