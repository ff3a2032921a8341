# SPDX-License-Identifier: Apache-2.0
"""pnt_volpath's residual-ratio shadow rays over the grid's learned control
(``shadow_estimator="residual-ratio"``; pnt_grid_enable_control).

Fixed seeds, independent progressive renders per side; a tile's standard
error comes from the spread of its runs (tile_z), so 3 SE follows the
estimators' own variance, and the negative control (a 1.5x denser cloud)
shows that the comparison would see a biased image."""
import numpy as np
import pytest

from conftest import tile_means, tile_z

RES = 32
RUNS = 12                # >= 12 runs per side: ~11 degrees of freedom
DELTA_RELATIVE = 0.25    # as test_mitsuba.py: quick raises for density 12


def runs(mi, scene, estimator, n, seed0=1, on_pass=None):
    from pnt.mitsuba import progressive
    out = []
    for k in range(n):
        integrator = progressive.make_integrator(
            delta_relative=DELTA_RELATIVE, shadow_estimator=estimator)
        hook = None if on_pass is None else \
            (lambda i, img, st, integ=integrator: on_pass(integ, i, st))
        out.append(progressive.render_progressive(
            scene, passes=4, spp=4, seed=seed0 + k, integrator=integrator,
            on_pass=hook))
    return out


@pytest.fixture(scope="module")
def ratio_tiles(mi, cloud):
    return [tile_means(r.image) for r in runs(mi, cloud, "ratio", RUNS,
                                              seed0=500)]


def test_residual_shadow_rays_agree_with_ratio_shadow_rays(mi, cloud,
                                                           ratio_tiles):
    res = runs(mi, cloud, "residual-ratio", RUNS)
    z = tile_z(ratio_tiles, [tile_means(r.image) for r in res])
    assert np.all(np.abs(z) < 3.0), np.round(z, 2)
    for r in res:
        assert r.grid.has_control
        assert r.stats[-1].clamp_rate < 0.005


def test_negative_control_a_denser_medium_is_detected(mi, scenes,
                                                      ratio_tiles):
    denser = mi.load_dict(scenes.cloud_scene(
        res=RES, density=scenes.cloud_density(peak=18.0)))
    res = runs(mi, denser, "residual-ratio", 4, seed0=900)
    z = tile_z(ratio_tiles, [tile_means(r.image) for r in res])
    assert np.max(np.abs(z)) > 6.0


def test_learned_control_changes_between_passes(mi, cloud):
    seen = []

    def keep(integrator, index, stats):
        g = integrator.grid
        seen.append((np.array(g.controls), np.array(g.floors),
                     np.array(g.majorants), stats))

    res = runs(mi, cloud, "residual-ratio", 1, seed0=77, on_pass=keep)[0]
    assert len(seen) >= 4
    for c, f, m, _ in seen:                # 0 <= floor <= control <= majorant
        assert np.all(f >= 0) and np.all(f <= c) and np.all(c <= m)
    moved = [float(np.abs(b[0] - a[0]).max()) for a, b in zip(seen, seen[1:])]
    assert all(d > 0 for d in moved), moved
    assert seen[-1][0].max() > 1.0          # the cloud's densities reach 12
    assert np.count_nonzero(seen[-1][1]) > 0   # floors learned inside it
    # residual shadow rays spend fewer evaluations than ratio's on it
    ratio = runs(mi, cloud, "ratio", 1, seed0=77)[0]
    assert res.stats[-1].evaluations < ratio.stats[-1].evaluations


def test_shadow_estimator_must_be_known(mi):
    # Mitsuba's plugin loader re-raises the plugin's ValueError as a
    # RuntimeError with its message.
    from pnt.mitsuba import progressive
    with pytest.raises((ValueError, RuntimeError), match="shadow_estimator"):
        progressive.make_integrator(shadow_estimator="residual")
