# SPDX-License-Identifier: Apache-2.0
"""pnt for Mitsuba 3: the ``pnt_volpath`` integrator and progressive rendering.

Set a Mitsuba variant first (``mi.set_variant('llvm_ad_rgb')``), then call
:func:`register` once per variant; :func:`render_progressive` renders N
passes of k samples with the pnt grid learned between passes.
"""
from .integrator import register, integrator_class
from .progressive import render_progressive, discover, ProgressiveResult

__all__ = ["register", "integrator_class", "render_progressive", "discover",
           "ProgressiveResult"]
