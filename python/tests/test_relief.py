"""python/tests/test_relief.py: `import relief` against the `relief` program (pytest).

Run by ctest (python_module) with RELIEF_BINARY and PYTHONPATH set; docs/python.md.
"""
import json
import os
import subprocess

import numpy as np
import pytest

import relief
import OpenImageIO as oiio

RELIEF = os.environ.get("RELIEF_BINARY", "relief")
SOURCE = os.environ.get("RELIEF_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
DEMO = os.path.join(SOURCE, "scenes", "demo.json")
SMALL = dict(width=40, height=30, spp=4, seed=3)


def read_exr_layers(path):
    """Every layer of a layered EXR as {name: H x W x C float32}, read by OpenImageIO alone."""
    image = oiio.ImageInput.open(path)
    assert image, oiio.geterror()
    spec = image.spec()
    pixels = image.read_image(0, 0, 0, spec.nchannels, "float")
    image.close()
    names = list(spec.channelnames)
    layers = {}
    for i, name in enumerate(names):
        layer, _, channel = name.rpartition(".")
        layers.setdefault(layer or "beauty", []).append((channel, pixels[:, :, i]))
    return {k: v for k, v in layers.items()}


def channel_order(layer):
    return {"beauty": "RGBA", "normal": "XYZ", "geonormal": "XYZ", "tangent": "XYZ", "uv": "UV",
            "depth": "Z", "position": "XYZ", "albedo": "RGB", "pom_depth": "Z"}[layer]


def test_render_equals_the_programs_exr(tmp_path):
    exr = tmp_path / "demo.exr"
    subprocess.run([RELIEF, "render", DEMO, "-o", str(exr), "--float", "--no-png", "-q",
                    "--width", "40", "--height", "30", "--spp", "4", "--seed", "3"], check=True)
    from_file = read_exr_layers(str(exr))
    arrays = relief.render(DEMO, **SMALL)
    assert arrays["beauty"].shape == (30, 40, 4)
    assert arrays["beauty"].dtype == np.float32
    assert arrays["beauty"][:, :, :3].mean() > 0.01  # lit
    for layer, channels in from_file.items():
        by_name = dict(channels)
        expected = np.stack([by_name[c] for c in channel_order(layer)], axis=-1)
        # The same renderer, settings and seed, written as 32-bit floats: the same values.
        np.testing.assert_array_equal(arrays[layer], expected, err_msg=layer)
    assert set(arrays) - {"info"} == set(from_file)


def test_render_a_dict_and_the_detail_modes():
    with open(DEMO) as f:
        scene = json.load(f)
    from_dict = relief.render(scene, **SMALL)
    from_file = relief.render(DEMO, **SMALL)
    np.testing.assert_array_equal(from_dict["beauty"], from_file["beauty"])
    scene["render"]["spp"] = 2
    assert relief.render(scene, width=8, height=6)["info"]["samples"] == 8 * 6 * 2
    aov = relief.render(DEMO, integrator="aov", **SMALL)
    assert np.isfinite(aov["normal"]).all()


def test_bad_input_raises_with_reliefs_message(tmp_path):
    with pytest.raises(ValueError, match="unknown option \"spp_count\""):
        relief.render(DEMO, spp_count=4)
    with pytest.raises(ValueError, match=r"materials\.m\.bsdf\.type: unknown BSDF plugin \"nope\""):
        relief.render({"materials": {"m": {"bsdf": {"type": "nope"}}}})
    with pytest.raises(ValueError, match="file not found|no such file"):
        relief.render(str(tmp_path / "missing.gltf"))
    with pytest.raises(ValueError, match="integrator \"magic\""):
        relief.render(DEMO, integrator="magic")


def test_plugins_list_their_schemas():
    plugins = {p["name"]: p for p in relief.plugins()}
    assert {"diffuse", "gltf_pbr", "normal_map", "bump_map", "parallax", "displacement"} <= set(plugins)
    diffuse = plugins["diffuse"]
    assert diffuse["kind"] == "bsdf" and diffuse["origin"] == ""
    reflectance = next(p for p in diffuse["params"] if p["name"] == "reflectance")
    assert reflectance["default"] == [0.8, 0.8, 0.8]
    assert (reflectance["min"], reflectance["max"]) == (0.0, 1.0)
    # The same list as the program's (its text listing names every plugin).
    listing = subprocess.run([RELIEF, "plugins"], check=True, capture_output=True, text=True).stdout
    for name in plugins:
        assert f"{name} (" in listing


def test_a_plugin_library_loads_into_the_module():
    folder = os.environ.get("RELIEF_TEST_PLUGIN_DIR")
    if not folder:
        pytest.skip("RELIEF_TEST_PLUGIN_DIR is not set (ctest sets it)")
    relief.load_plugins(os.path.join(folder, "test_matte"))
    plugins = {p["name"]: p for p in relief.plugins()}
    assert plugins["test_matte"]["origin"].endswith("libtest_matte.so")
    scene = {"render": {"width": 24, "height": 16, "spp": 2},
             "lights": [{"type": "environment", "radiance": 1}],
             "materials": {"m": {"bsdf": {"type": "test_matte", "reflectance": [0.5, 0.5, 0.5]}},
                           "d": {"bsdf": {"type": "diffuse", "reflectance": [0.5, 0.5, 0.5]}}},
             "objects": [{"shape": "sphere", "radius": 1, "material": "m"}]}
    with_plugin = relief.render(scene)
    scene["objects"][0]["material"] = "d"
    np.testing.assert_allclose(with_plugin["beauty"], relief.render(scene)["beauty"], atol=1e-6)


def test_compare_returns_the_metrics(tmp_path):
    scene = os.path.join(SOURCE, "scenes", "compare", "golf_ball.json")
    result = relief.compare(scene, str(tmp_path / "cmp"), modes=["none", "bump"], elevations=[60],
                            spp=2, width=48, height=36)
    assert result["modes"] == ["none", "bump"]
    with open(tmp_path / "cmp" / "metrics.json") as f:
        written = json.load(f)
    assert os.path.exists(result["report"])
    # Every row the program writes, with its value.
    assert len(result["rows"]) > 0
    flat = json.dumps(written)
    for row in result["rows"][:20]:
        assert row["metric"] in flat
    # Bump is closer to the displaced golf ball than no detail, inside the object.
    assert result["means"]["bump"]["interior"]["relmse"] < result["means"]["none"]["interior"]["relmse"]
