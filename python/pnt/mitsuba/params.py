# SPDX-License-Identifier: Apache-2.0
"""pnt_volpath's plugin parameters: read from mi.Properties and validated
when the plugin is constructed (as Mitsuba's own integrators do), so a bad
scene fails at load time with the plugin's message, never at the first
render inside a Dr.Jit error."""
import ctypes
import dataclasses
import math

import pnt
from pnt import _lib, schedule as _schedule
from pnt._lib import lib


@dataclasses.dataclass(frozen=True)
class Params:
    max_depth: int
    rr_depth: int
    hide_emitters: bool
    grid_resolution: int
    policy: dict
    progressive: bool
    pass_spp: int
    schedule: dict
    sweep_points: int
    shadow_estimator: str = "ratio"


def _fail(message):
    raise ValueError("pnt_volpath: " + message)


def _integer(props, name, default, lo, hi):
    value = props.get(name, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail('"%s" must be an integer (got %r)' % (name, value))
    if isinstance(value, float) and not value.is_integer():
        _fail('"%s" must be an integer (got %r)' % (name, value))
    value = int(value)
    if not lo <= value <= hi:
        _fail('"%s" must be in [%d, %d] (got %d)' % (name, lo, hi, value))
    return value


def _number(props, name, default):
    value = props.get(name, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail('"%s" must be a number (got %r)' % (name, value))
    value = float(value)
    if math.isnan(value):
        _fail('"%s" is NaN' % name)
    return value


def _boolean(props, name, default):
    value = props.get(name, default)
    if not isinstance(value, bool):
        _fail('"%s" must be a boolean (got %r)' % (name, value))
    return value


def _check_policy(resolution, policy):
    """The core's own validation of the grid settings (pnt_grid_desc_validate
    over a unit box), so the plugin refuses exactly what pnt would."""
    c = _lib.GridDesc()
    lib.pnt_grid_desc_init(ctypes.byref(c))
    for i in range(3):
        c.box_min[i], c.box_max[i], c.resolution[i] = 0.0, 1.0, resolution
    for key, value in policy.items():
        setattr(c, key, value)
    status = lib.pnt_grid_desc_validate(ctypes.byref(c))
    if status != 0:
        _fail("invalid grid settings: %s" %
              lib.pnt_last_error_message().decode(errors="replace"))


SHADOW_ESTIMATORS = ("ratio", "residual-ratio")


def _choice(props, name, default, choices):
    value = props.get(name, default)
    if value not in choices:
        _fail('"%s" must be one of %s (got %r)'
              % (name, ", ".join('"%s"' % c for c in choices), value))
    return value


def read(props):
    """Params from the plugin's properties; ValueError naming the first bad
    one."""
    depth = _integer(props, "max_depth", -1, -(2 ** 31), 2 ** 31 - 1)
    if depth < -1:
        _fail('"max_depth" must be set to -1 (infinite) or a value >= 0 '
              '(got %d)' % depth)
    rr_depth = _integer(props, "rr_depth", 5, -(2 ** 31), 2 ** 31 - 1)
    if rr_depth <= 0:
        _fail('"rr_depth" must be set to a value greater than zero (got %d)'
              % rr_depth)
    resolution = _integer(props, "grid_resolution", 16, 1, 4096)
    d = pnt.GridDesc()                            # the core's defaults
    policy = {key: _number(props, key, getattr(d, key)) for key in
              ("initial_majorant", "delta_absolute", "delta_relative",
               "max_majorant")}
    _check_policy(resolution, policy)
    core = _schedule.defaults()
    sched = dict(
        discovery_rounds=_integer(props, "discovery_rounds",
                                  core["discovery_rounds"], 0, 64),
        warmup=int(_boolean(props, "warmup", bool(core["warmup"]))),
        warmup_max_share=_number(props, "warmup_max_share",
                                 core["warmup_max_share"]))
    if not 0.0 <= sched["warmup_max_share"] <= 1.0:
        _fail('"warmup_max_share" must be in [0, 1]')
    return Params(
        max_depth=depth, rr_depth=rr_depth,
        hide_emitters=_boolean(props, "hide_emitters", False),
        grid_resolution=resolution, policy=policy,
        progressive=_boolean(props, "progressive", True),
        pass_spp=_integer(props, "pass_spp", 4, 1, 2 ** 20),
        schedule=sched,
        sweep_points=_integer(props, "sweep_points", 8, 0, 64),
        shadow_estimator=_choice(props, "shadow_estimator", "ratio",
                                 SHADOW_ESTIMATORS))
