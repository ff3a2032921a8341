# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures: the Mitsuba variant (llvm_ad_rgb unless PNT_MI_VARIANT
names another, e.g. cuda_ad_rgb) with pnt_volpath registered, the scenes
module and its cloud scene, and per-tile statistics for image
comparisons."""
import os

import numpy as np
import pytest


@pytest.fixture(scope="session")
def mi():
    mitsuba = pytest.importorskip("mitsuba")
    variant = os.environ.get("PNT_MI_VARIANT", "llvm_ad_rgb")
    if variant not in mitsuba.variants():
        pytest.skip("Mitsuba variant %s not available" % variant)
    mitsuba.set_variant(variant)
    import pnt.mitsuba
    pnt.mitsuba.register()
    return mitsuba


@pytest.fixture(scope="session")
def scenes(mi):
    """pnt.mitsuba.scenes, imported once the variant is set."""
    from pnt.mitsuba import scenes as s
    return s


@pytest.fixture(scope="module")
def cloud(mi, scenes, request):
    """The procedural cloud scene at the test module's resolution RES."""
    return mi.load_dict(scenes.cloud_scene(res=request.module.RES))


def tile_means(image, tile=8):
    """Mean over each tile x tile block of the channel-mean image."""
    lum = np.asarray(image, dtype=np.float64).mean(axis=2)
    h, w = lum.shape
    return lum.reshape(h // tile, tile, w // tile, tile).mean(axis=(1, 3))


def tile_z(runs_a, runs_b):
    """Per-tile z scores of the difference of two sets of independent runs
    (arrays runs x tiles_y x tiles_x), each side's standard error from the
    spread of its own runs."""
    a, b = np.asarray(runs_a), np.asarray(runs_b)
    se = np.sqrt(a.var(axis=0, ddof=1) / len(a) + b.var(axis=0, ddof=1) / len(b))
    return (a.mean(axis=0) - b.mean(axis=0)) / se
