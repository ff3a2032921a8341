# SPDX-License-Identifier: Apache-2.0
"""pnt_volpath the way Mitsuba users render: plain ``mi.render`` (or an XML
scene that names the integrator) is a whole progressive render, every
scene either renders right or is refused, and parameters mean what they
mean for Mitsuba's volpath.

Image comparisons: independent runs per side (fixed seeds), a tile's
standard error from the spread of its side's runs, |z| < 3 per 8x8 tile;
every scene has a negative control (the paper's method: no discovery, no
warm-up) that the same comparison rejects."""
import math
import os

import numpy as np
import pytest

from conftest import tile_means


def tile_z(runs_a, runs_b):
    """conftest's per-tile z, with each side's standard error floored at
    float32 rounding (1e-5 of the tile's mean): a tile that only sees the
    constant environment has no spread at all, and is then compared to
    rounding precision instead of dividing by zero."""
    a, b = np.asarray(runs_a), np.asarray(runs_b)
    floor = 1e-5 * np.maximum(np.abs(a.mean(axis=0)), 1e-3)
    se = np.sqrt(np.maximum(a.var(axis=0, ddof=1) / len(a), floor ** 2) +
                 np.maximum(b.var(axis=0, ddof=1) / len(b), floor ** 2))
    return (a.mean(axis=0) - b.mean(axis=0)) / se

RES = 32
RUNS_VOLPATH = 16
RUNS = 12
SPP = 16


def _volpath_tiles(mi, scene, runs=RUNS_VOLPATH, spp=SPP, **params):
    integrator = mi.load_dict(dict(type="volpath", **params))
    return [tile_means(mi.render(scene, integrator=integrator, spp=spp,
                                 seed=1000 + k)) for k in range(runs)]


def _pnt_tiles(mi, make_scene, runs=RUNS, spp=SPP, seed0=1, **params):
    """Plain mi.render, a fresh pnt_volpath per run (independent grids)."""
    out = []
    for k in range(runs):
        scene = make_scene()
        integrator = mi.load_dict(dict(type="pnt_volpath", **params))
        out.append(tile_means(mi.render(scene, integrator=integrator,
                                        spp=spp, seed=seed0 + k)))
    return out


PAPER = dict(discovery_rounds=0, warmup=False, sweep_points=0)


def _cause(exc_info, kind):
    """mi.render runs the integrator inside dr.custom, which re-raises an
    error of render() as RuntimeError with the original as its cause."""
    e = exc_info.value
    while e is not None and not isinstance(e, kind):
        e = e.__cause__
    assert e is not None, exc_info.value
    return e


def _sensor(mi, origin, target, fov=40, medium=None):
    sensor = {"type": "perspective", "fov": fov,
              "to_world": mi.ScalarTransform4f().look_at(
                  origin=origin, target=target, up=[0, 1, 0]),
              "film": {"type": "hdrfilm", "width": RES, "height": RES,
                       "rfilter": {"type": "box"}, "pixel_format": "rgb"},
              "sampler": {"type": "independent", "sample_count": SPP}}
    if medium is not None:
        sensor["medium"] = {"type": "ref", "id": medium}
    return sensor


XML = """<scene version="3.0.0">
  <integrator type="pnt_volpath"/>
  <sensor type="perspective">
    <float name="fov" value="40"/>
    <transform name="to_world">
      <lookat origin="0.5, 1.5, 5" target="0, -0.2, 0" up="0, 1, 0"/>
    </transform>
    <film type="hdrfilm">
      <integer name="width" value="{res}"/>
      <integer name="height" value="{res}"/>
      <rfilter type="box"/>
      <string name="pixel_format" value="rgb"/>
    </film>
    <sampler type="independent"><integer name="sample_count" value="{spp}"/></sampler>
  </sensor>
  <emitter type="constant"><rgb name="radiance" value="0.6, 0.7, 0.9"/></emitter>
  <emitter type="point">
    <point name="position" x="2" y="3" z="2"/>
    <rgb name="intensity" value="12, 11, 9"/>
  </emitter>
  <shape type="cube">
    <bsdf type="null"/>
    <medium type="heterogeneous" name="interior">
      <float name="albedo" value="0.8"/>
      <volume type="gridvolume" name="sigma_t">
        <string name="filename" value="{vol}"/>
        <transform name="to_world">
          <translate value="-1, -1, -1"/>
          <scale value="2"/>
        </transform>
      </volume>
      <phase type="hg"><float name="g" value="0.3"/></phase>
    </medium>
  </shape>
  <shape type="rectangle">
    <transform name="to_world">
      <scale value="3"/>
      <rotate x="1" angle="-90"/>
      <translate value="0, -1.05, 0"/>
    </transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.45, 0.4"/></bsdf>
  </shape>
</scene>
"""


def test_plain_mi_render_of_an_xml_scene_agrees_with_volpath(mi, scenes,
                                                             tmp_path):
    vol = tmp_path / "cloud.vol"
    mi.VolumeGrid(scenes.cloud_density()[..., None]).write(str(vol))
    xml = tmp_path / "scene.xml"
    xml.write_text(XML.format(res=RES, spp=SPP, vol=vol))
    reference = _volpath_tiles(mi, mi.load_file(str(xml)))
    # The scene's own integrator, the user's call: mi.render(scene).
    ours = []
    for k in range(RUNS):
        scene = mi.load_file(str(xml))
        ours.append(tile_means(mi.render(scene, seed=1 + k)))
        record = scene.integrator().last_render
        assert record.discovery and sum(w > 0 for w in record.weights) == 4
        assert scene.integrator().grid.pass_count > 4    # it learned
    z = tile_z(reference, ours)
    assert np.all(np.abs(z) < 3.0), np.round(z, 2)
    # Negative control: the same calls with the paper's method.
    worse = []
    for k in range(4):
        scene = mi.load_file(str(xml))
        integrator = mi.load_dict(dict(type="pnt_volpath", **PAPER))
        worse.append(tile_means(mi.render(scene, integrator=integrator,
                                          seed=1 + k)))
    assert np.max(np.abs(tile_z(reference, worse))) > 6.0


def _cloud_variant(mi, scenes, sensor):
    def make():
        d = scenes.cloud_scene(res=RES)
        d["sensor"] = sensor
        return mi.load_dict(d)
    return make


def _medium_scene(mi, scenes, sensor):
    """The cloud with its medium declared by id (so a sensor can sit in
    it)."""
    def make():
        d = scenes.cloud_scene(res=RES)
        medium = d["cube"].pop("interior")
        d["fog"] = medium
        d["cube"]["interior"] = {"type": "ref", "id": "fog"}
        d["sensor"] = sensor
        return mi.load_dict(d)
    return make


@pytest.mark.parametrize("case", ["close_up", "camera_inside"])
def test_media_the_camera_does_not_see_are_learned(mi, scenes, case):
    if case == "close_up":
        # Half of the cube outside the view; the point light's shadow rays
        # cross the unseen half.
        make = _cloud_variant(mi, scenes, _sensor(mi, [1.6, 0.3, 2.2],
                                                  [0.9, -0.3, 0.0], fov=30))
    else:
        make = _medium_scene(mi, scenes, _sensor(mi, [0.0, 0.0, 0.7],
                                                 [0.0, -0.3, -1.0], fov=70,
                                                 medium="fog"))
    reference = _volpath_tiles(mi, make())
    ours = _pnt_tiles(mi, make)
    z = tile_z(reference, ours)
    assert np.all(np.abs(z) < 3.0), np.round(z, 2)
    worse = _pnt_tiles(mi, make, runs=4, **PAPER)
    assert np.max(np.abs(tile_z(reference, worse))) > 6.0, case


def test_an_exterior_medium_is_refused_with_a_clear_message(mi, scenes):
    d = scenes.cloud_scene(res=8)
    d["cube"]["exterior"] = {"type": "homogeneous", "sigma_t": 0.3,
                             "albedo": 0.5}
    scene = mi.load_dict(d)
    integrator = mi.load_dict({"type": "pnt_volpath"})
    with pytest.raises(Exception) as info:
        mi.render(scene, integrator=integrator, spp=1)
    assert "exterior medium" in str(_cause(info, ValueError))


def test_a_grid_is_tied_to_its_scene(mi, scenes):
    import pnt
    integrator = mi.load_dict({"type": "pnt_volpath"})
    mi.render(mi.load_dict(scenes.cloud_scene(res=8)), integrator=integrator,
              spp=1)
    other = scenes.cloud_scene(res=8)
    other["cube"]["to_world"] = mi.ScalarTransform4f().scale(1.5)
    with pytest.raises(Exception) as info:
        mi.render(mi.load_dict(other), integrator=integrator, spp=1)
    assert "not made for this scene" in str(_cause(info, pnt.MismatchError))
    # The same scene again continues learning (no error, grid carried on).
    before = integrator.grid.pass_count
    mi.render(mi.load_dict(scenes.cloud_scene(res=8)), integrator=integrator,
              spp=1)
    assert integrator.grid.pass_count == before + 1


def test_nan_densities_give_no_nan_pixel(mi, scenes):
    import drjit as dr

    class Holey(scenes.ProceduralVolume):
        def eval_1(self, it, active=True):
            d = super().eval_1(it, active)
            return dr.select(it.p.x > 0.2, dr.nan, d)

    scene = mi.load_dict(scenes.cloud_scene(res=RES, volume=Holey()))
    integrator = mi.load_dict({"type": "pnt_volpath"})
    image = np.asarray(mi.render(scene, integrator=integrator, spp=4))
    assert np.all(np.isfinite(image))
    assert sum(s.invalid for s in integrator.last_render.passes) > 0


def test_hide_emitters_and_max_depth_zero_match_volpath(mi, scenes):
    scene = mi.load_dict(scenes.cloud_scene(res=RES))
    for params in ({"max_depth": 0}, {"max_depth": 0, "hide_emitters": True}):
        ours = np.asarray(mi.render(scene, spp=2, integrator=mi.load_dict(
            dict(type="pnt_volpath", **params))))
        theirs = np.asarray(mi.render(scene, spp=2, integrator=mi.load_dict(
            dict(type="volpath", **params))))
        assert np.all(ours == 0) and np.all(theirs == 0), params
    hidden = dict(hide_emitters=True)
    reference = _volpath_tiles(mi, scene, runs=12, spp=8, **hidden)
    ours = [tile_means(mi.render(scene, spp=8, seed=1 + k,
                                 integrator=mi.load_dict(dict(
                                     type="pnt_volpath", **hidden))))
            for k in range(12)]
    z = tile_z(reference, ours)
    assert np.all(np.abs(z) < 3.0), np.round(z, 2)
    # The environment seen directly is hidden: the top row of tiles (sky
    # only) is far darker than with the emitters shown.
    shown = tile_means(mi.render(scene, spp=8, integrator=mi.load_dict(
        {"type": "pnt_volpath"})))
    assert np.mean(ours, axis=0)[0].max() < 0.5 * shown[0].min()


@pytest.mark.parametrize("params,message", [
    ({"grid_resolution": 0}, "grid_resolution"),
    ({"grid_resolution": -3}, "grid_resolution"),
    ({"grid_resolution": 5000}, "grid_resolution"),
    ({"grid_resolution": 2.7}, "must be an integer"),
    ({"initial_majorant": -1.0}, "invalid grid settings"),
    ({"delta_absolute": math.nan}, "delta_absolute"),
    ({"max_depth": -5}, "max_depth"),
    ({"rr_depth": 0}, "rr_depth"),
    ({"rr_depth": -1}, "rr_depth"),
    ({"pass_spp": 0}, "pass_spp"),
    ({"warmup_max_share": 2.0}, "warmup_max_share"),
])
def test_bad_parameters_fail_at_construction(mi, params, message):
    with pytest.raises(Exception, match=message) as info:
        mi.load_dict(dict(type="pnt_volpath", **params))
    assert "pnt_volpath" in str(info.value)


def test_cli_refuses_what_it_cannot_do_before_rendering(mi, tmp_path,
                                                        capsys):
    from pnt.mitsuba import cli
    assert cli.main(["builtin:cloud", "--variant", "scalar_rgb"]) == 2
    assert "not supported" in capsys.readouterr().err
    missing = tmp_path / "no" / "such" / "dir" / "out.exr"
    assert cli.main(["builtin:cloud", "--variant", mi.variant(), "--out",
                     str(missing)]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert cli.main(["builtin:cloud", "--variant", mi.variant(), "--out",
                     str(tmp_path) + os.sep]) == 2
