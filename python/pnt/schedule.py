# SPDX-License-Identifier: Apache-2.0
"""The pass schedule (pnt_schedule.h): discovery rounds, the warm-up rule
and the pass weights, decided by the C core so that every renderer (pnt-
render, the pbrt-v4 adapter, the Mitsuba integrator) follows one rule.

A :class:`Schedule` is fed the :class:`pnt.PassStats` of every discovery
round and image-phase pass; it says whether to run another discovery round
and which passes enter the image. The decision for pass k uses only the
passes before k. One Schedule per render, used by one thread.

The C schedule is opaque (ABI 2): this module holds a handle and calls its
functions (create, the decisions, the accessors, set_image_passes,
save/load); it knows no layout but the descriptor's. A library of ABI 0 or
1 has no opaque schedule: Schedule() then raises PntError.
"""
import ctypes
import math

from . import _lib
from ._lib import lib
from ._structs import ScheduleDesc as _Desc
from .errors import check, InvalidArgumentError, PntError

_p = ctypes.c_void_p
_stats_p = ctypes.POINTER(_lib.PassStats)
_u64 = ctypes.c_uint64
_FUNCTIONS = {
    "pnt_schedule_desc_init": (None, [ctypes.POINTER(_Desc)]),
    "pnt_schedule_create": (ctypes.c_int, [ctypes.POINTER(_Desc), _u64,
                                           ctypes.POINTER(_p)]),
    "pnt_schedule_destroy": (None, [_p]),
    "pnt_schedule_discovering": (ctypes.c_int, [_p]),
    "pnt_schedule_discovery_points": (ctypes.c_uint32, [_p]),
    "pnt_schedule_end_round": (None, [_p, _stats_p]),
    "pnt_schedule_pass_weight": (ctypes.c_double, [_p, ctypes.c_double]),
    "pnt_schedule_end_pass": (ctypes.c_int, [_p, _stats_p, ctypes.c_double]),
    "pnt_schedule_done": (ctypes.c_int, [_p]),
    "pnt_schedule_set_image_passes": (ctypes.c_int, [_p, _u64]),
    "pnt_schedule_get_desc": (None, [_p, ctypes.POINTER(_Desc)]),
    "pnt_schedule_image_passes": (_u64, [_p]),
    "pnt_schedule_rounds": (ctypes.c_uint32, [_p]),
    "pnt_schedule_discovery_evaluations": (ctypes.c_double, [_p]),
    "pnt_schedule_passes": (_u64, [_p]),
    "pnt_schedule_warmup_passes": (_u64, [_p]),
    "pnt_schedule_entered_passes": (_u64, [_p]),
    "pnt_schedule_entered_samples": (ctypes.c_double, [_p]),
    "pnt_schedule_warming": (ctypes.c_int, [_p]),
    "pnt_schedule_state_size": (_u64, [_p]),
    "pnt_schedule_save": (ctypes.c_int, [_p, ctypes.c_void_p, _u64,
                                         ctypes.POINTER(_u64)]),
    "pnt_schedule_load": (ctypes.c_int, [ctypes.c_char_p, _u64,
                                         ctypes.POINTER(_p)]),
}
# the opaque schedule came with ABI 2; an older library lacks it
AVAILABLE = all(hasattr(lib, name) for name in _FUNCTIONS)
if AVAILABLE:
    for _name, (_res, _args) in _FUNCTIONS.items():
        _fn = getattr(lib, _name)
        _fn.restype = _res
        _fn.argtypes = _args

_DESC_FIELDS = tuple(name for name, _ in _Desc._fields_)


def _need():
    if not AVAILABLE:
        raise PntError("pnt: %s (ABI %d) has no opaque pnt_schedule; the "
                       "schedule needs ABI 2" % (_lib.PATH, _lib.ABI_VERSION))


def defaults():
    """pnt_schedule_desc_init's values, as a dict."""
    d = _Desc()
    lib.pnt_schedule_desc_init(ctypes.byref(d))
    return {name: getattr(d, name) for name in _DESC_FIELDS}


def _c_stats(stats):
    s = _lib.PassStats()
    for name, _ in s._fields_:
        setattr(s, name, getattr(stats, name))
    return s


class Schedule:
    """pnt_schedule for a render of ``image_passes`` passes (0: open-ended).
    Keyword arguments override pnt_schedule_desc's defaults
    (discovery_rounds, discovery_budget, warmup, warmup_max_share,
    settle_clamp_rate, settle_fraction_change); bad values raise
    InvalidArgumentError with the core's message."""

    def __init__(self, image_passes=0, **desc):
        _need()
        self._h = None
        unknown = set(desc) - set(_DESC_FIELDS)
        if unknown:
            raise InvalidArgumentError("pnt: unknown schedule settings %s" %
                                       sorted(unknown))
        _check_passes(image_passes)
        d = _Desc()
        lib.pnt_schedule_desc_init(ctypes.byref(d))
        for name, value in desc.items():
            if name in ("discovery_rounds", "warmup"):
                if isinstance(value, bool):
                    value = int(value)
                if not isinstance(value, int) or not 0 <= value < 2 ** 31:
                    raise InvalidArgumentError(
                        "pnt: schedule %s must be a non-negative integer" % name)
            else:
                value = float(value)
                if math.isnan(value):
                    raise InvalidArgumentError("pnt: schedule %s is NaN" % name)
            setattr(d, name, value)
        h = _p()
        check(lib.pnt_schedule_create(ctypes.byref(d), image_passes,
                                      ctypes.byref(h)))
        self._h = h

    @classmethod
    def load(cls, state):
        """A Schedule from bytes written by :meth:`save`; damaged,
        truncated or newer states raise CorruptDataError /
        UnsupportedVersionError."""
        _need()
        state = bytes(state)
        h = _p()
        check(lib.pnt_schedule_load(state, len(state), ctypes.byref(h)))
        self = cls.__new__(cls)
        self._h = h
        return self

    def __del__(self):
        h = getattr(self, "_h", None)
        if h is not None and AVAILABLE:
            lib.pnt_schedule_destroy(h)
            self._h = None

    def save(self):
        """The state as bytes (pnt_schedule_save: versioned, checksummed)."""
        n = int(lib.pnt_schedule_state_size(self._h))
        buf = ctypes.create_string_buffer(n)
        written = _u64()
        check(lib.pnt_schedule_save(self._h, buf, n, ctypes.byref(written)))
        return buf.raw[:written.value]

    def discovering(self):
        """True: run (another) discovery round now."""
        return bool(lib.pnt_schedule_discovering(self._h))

    def discovery_points(self):
        """Stratified probe points per segment for the next round (2^r)."""
        return int(lib.pnt_schedule_discovery_points(self._h))

    def end_round(self, stats):
        """Feeds the pnt.PassStats of the discovery round just ended."""
        lib.pnt_schedule_end_round(self._h, ctypes.byref(_c_stats(stats)))

    def pass_weight(self, samples):
        """Weight of the next pass in the image: 0 (warm-up) or samples."""
        return float(lib.pnt_schedule_pass_weight(self._h, float(samples)))

    def end_pass(self, stats, samples):
        """Feeds the pnt.PassStats of the image-phase pass just ended."""
        check(lib.pnt_schedule_end_pass(self._h, ctypes.byref(_c_stats(stats)),
                                        float(samples)))

    def done(self):
        """True once image_passes passes have entered the image."""
        return bool(lib.pnt_schedule_done(self._h))

    def set_image_passes(self, image_passes):
        """Sets N; after passes only an N whose warm-up cap decides them
        the same way (else MismatchError, nothing changed)."""
        _check_passes(image_passes)
        check(lib.pnt_schedule_set_image_passes(self._h, image_passes))

    @property
    def desc(self):
        d = _Desc()
        lib.pnt_schedule_get_desc(self._h, ctypes.byref(d))
        return {name: getattr(d, name) for name in _DESC_FIELDS}

    @property
    def image_passes(self):
        return int(lib.pnt_schedule_image_passes(self._h))

    @property
    def rounds(self):
        return int(lib.pnt_schedule_rounds(self._h))

    @property
    def discovery_evaluations(self):
        return float(lib.pnt_schedule_discovery_evaluations(self._h))

    @property
    def passes(self):
        return int(lib.pnt_schedule_passes(self._h))

    @property
    def warmup_passes(self):
        return int(lib.pnt_schedule_warmup_passes(self._h))

    @property
    def entered_passes(self):
        return int(lib.pnt_schedule_entered_passes(self._h))

    @property
    def entered_samples(self):
        return float(lib.pnt_schedule_entered_samples(self._h))

    @property
    def warming(self):
        return bool(lib.pnt_schedule_warming(self._h))


def _check_passes(image_passes):
    if isinstance(image_passes, bool) or not isinstance(image_passes, int) \
            or not 0 <= image_passes < 2 ** 64:
        raise InvalidArgumentError(
            "pnt: image_passes must be an integer in [0, 2^64)")
