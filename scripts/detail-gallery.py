#!/usr/bin/env python3
"""Renders the pictures of docs/parallax.md, docs/displacement.md and docs/normal-mapping.md.

  scripts/detail-gallery.py [parallax|displacement|normal ...] [--relief build/tools/relief]
                            [--spp 32] [--out docs/images]

Each panel is the same scene with one thing changed (the parallax method of every material, its
self_shadow, or --detail), rendered at 480 x 270, labelled (oiiotool --text with DejaVu Sans when
that font is installed) and tiled with oiiotool --mosaic into:
  parallax-methods.png  offset, offset_limited, steep, pom, relief and the height as a normal map,
                        along the wall at a grazing angle;
  parallax-shadows.png  pom with self_shadow none, hard and soft on the cobblestones, low sun;
  parallax-modes.png    --detail none, normal, bump and pom from the front (the block's outline
                        is the cube's in every mode: POM keeps the flat silhouette).
From scenes/displacement.json (the golf ball and the brick wall):
  displacement-modes.png     --detail normal, pom and displacement along the wall;
  displacement-outline.png   the same three on the ball's upper outline against the sky.
From scenes/brick_wall.json (the normal-mapped brick wall, close along it):
  normal-policies.png        --detail normal with normal_policy leave, flip, bend, microfacet;
  normal-terminators.png     --detail normal with terminator none, chiang and conty, low sun;
  terminator-offset.png      a 10-segment smooth-shaded sphere under a sun from the side,
                             terminator_offset false and true (Hanika 2021).
Built here (a glossy metal plane with a normal map of 24 random plane waves, tiled 16 times,
seen 35 cm above it towards a low sun):
  normal-filtering.png       1024 spp point-sampled reference; 4 spp with normal_map
                             filtering none, toksvig and lean.
"""
import argparse
import json
import math
import os
import random
import subprocess
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PARALLAX = os.path.join(ROOT, "scenes", "parallax.json")
DISPLACEMENT = os.path.join(ROOT, "scenes", "displacement.json")
BRICK_WALL = os.path.join(ROOT, "scenes", "brick_wall.json")
FONT = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"


def with_parallax(scene, **params):
    for material in scene["materials"].values():
        for d in material.get("detail", []):
            if d.get("type") == "parallax":
                d.update(params)
    return scene


def render_panel(args, scene_path, label, change, extra, workdir, spp=None):
    with open(scene_path) as f:
        scene = json.load(f)
    scene = change(scene)
    fd, vpath = tempfile.mkstemp(prefix=".gallery-", suffix=".json",
                                 dir=os.path.dirname(scene_path))
    with os.fdopen(fd, "w") as f:
        json.dump(scene, f)
    out = os.path.join(workdir, f"{len(os.listdir(workdir)):02d}.exr")
    try:
        subprocess.run([args.relief, "render", vpath, "-o", out, "--spp", str(spp or args.spp),
                        "--width", "480", "--height", "270", "--quiet"] + extra, check=True)
    finally:
        os.unlink(vpath)
    png = out[:-4] + ".png"
    labelled = out[:-4] + "-label.png"
    if os.path.exists(FONT):
        subprocess.run(["oiiotool", png, f"--text:x=12:y=30:size=22:color=1,1,1:font={FONT}",
                        label, "-o", labelled], check=True)
        return labelled
    return png


def mosaic(panels, columns, path):
    rows = (len(panels) + columns - 1) // columns
    tmp = path + ".tmp.png"
    subprocess.run(["oiiotool", "--nosoftwareattrib"] + panels +
                   ["--mosaic:pad=4", f"{columns}x{rows}", "--eraseattrib", ".*", "-o", tmp],
                   check=True)
    os.replace(tmp, path)
    print("wrote", os.path.relpath(path, ROOT))


def parallax_pictures(args, panel):
    wall = ["--camera", "wall"]
    methods = []
    for m in ("offset", "offset_limited", "steep", "pom", "relief"):
        mode = "parallax" if m.startswith("offset") else "pom"
        methods.append(panel(m, lambda s, m=m: with_parallax(s, method=m),
                             wall + ["--detail", mode]))
    methods.append(panel("normal map of the height", extra=wall + ["--detail", "normal"]))
    mosaic(methods, 3, os.path.join(args.out, "parallax-methods.png"))

    def low_sun(s, shadow):
        for light in s["lights"]:
            if light["type"] == "sun":
                light["direction"] = [-0.35, -0.17, -0.92]
        return with_parallax(s, self_shadow=shadow)

    shadows = [panel(f"pom, self_shadow {sh}", lambda s, sh=sh: low_sun(s, sh),
                     ["--camera", "grazing"]) for sh in ("none", "hard", "soft")]
    mosaic(shadows, 3, os.path.join(args.out, "parallax-shadows.png"))

    modes = [panel(f"--detail {m}", extra=["--camera", "front", "--detail", m])
             for m in ("none", "normal", "bump", "pom")]
    mosaic(modes, 2, os.path.join(args.out, "parallax-modes.png"))


def displacement_pictures(args, panel):
    for camera, name in (("grazing", "displacement-modes.png"),
                         ("close", "displacement-outline.png")):
        panels = [panel(f"--detail {m}", extra=["--camera", camera, "--detail", m])
                  for m in ("normal", "pom", "displacement")]
        mosaic(panels, 3, os.path.join(args.out, name))


def normal_pictures(args, panel):
    def close_up(s, sun=None):
        # Along the wall from its right, close: where mapped normals face away from the viewer.
        s["cameras"].append({"name": "along", "position": [1.9, 1.05, 0.12],
                             "look_at": [0.2, 1.0, -0.2], "fov": 24})
        for light in s["lights"]:
            if light["type"] == "sun" and sun:
                light["direction"] = sun
        return s

    along = ["--camera", "along"]
    policies = [panel(f"normal_policy {p}", close_up, along + ["--detail", f"normal+{p}"])
                for p in ("leave", "flip", "bend", "microfacet")]
    mosaic(policies, 2, os.path.join(args.out, "normal-policies.png"))
    low_sun = [0.95, -0.12, -0.28]  # grazing the wall from the right
    terminators = [panel(f"terminator {t}", lambda s: close_up(s, low_sun),
                         along + ["--detail", "normal+" + ("noterminator" if t == "none" else t)])
                   for t in ("none", "chiang", "conty")]
    mosaic(terminators, 3, os.path.join(args.out, "normal-terminators.png"))

    def coarse_sphere(s, offset):
        return {"version": 1, "render": {"max_depth": 1},
                "cameras": [{"name": "c", "position": [0, 0, 6], "look_at": [0, 0, 0], "fov": 24}],
                "lights": [{"type": "sun", "direction": [-0.9, -0.27, 0.32], "irradiance": 3}],
                "materials": {"m": {"bsdf": {"type": "diffuse", "reflectance": 0.8,
                                             "terminator_offset": offset}}},
                "objects": [{"name": "s", "shape": "sphere", "radius": 1, "resolution": 10,
                             "material": "m"}]}

    offsets = [panel(f"terminator_offset {str(o).lower()}", lambda s, o=o: coarse_sphere(s, o))
               for o in (False, True)]
    mosaic(offsets, 2, os.path.join(args.out, "terminator-offset.png"))


def write_wave_normal_map(path, size=512, waves=24, slope=0.3, seed=7):
    """A tangent-space normal map (binary PPM) of `waves` plane waves with integer wave vectors
    (so that it tiles), scaled so that each slope component has standard deviation `slope`."""
    rng = random.Random(seed)
    ks = []
    while len(ks) < waves:
        k = (rng.randint(-24, 24), rng.randint(-24, 24))
        if math.hypot(*k) >= 8:
            ks.append((k, rng.uniform(0, 2 * math.pi)))
    amplitude = slope / math.sqrt(sum(0.5 * (2 * math.pi * k[0]) ** 2 for k, _ in ks))
    pixels = bytearray()
    for y in range(size):
        v = (y + 0.5) / size
        for x in range(size):
            u = (x + 0.5) / size
            gx = gy = 0.0
            for (kx, ky), phase in ks:
                c = amplitude * 2 * math.pi * math.cos(2 * math.pi * (kx * u + ky * v) + phase)
                gx += c * kx
                gy += c * ky
            n = (-gx, gy, 1.0)
            length = math.sqrt(n[0] ** 2 + n[1] ** 2 + 1.0)
            pixels += bytes(round(255 * (0.5 * c / length + 0.5)) for c in n)
    with open(path, "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (size, size) + bytes(pixels))


def filtering_pictures(args, panel, work):
    normal_map = os.path.join(work, "waves.ppm")
    write_wave_normal_map(normal_map)

    def plane(s, filtering):
        return {"version": 1, "render": {"max_depth": 3, "filter": "box"},
                "cameras": [{"name": "grazing", "position": [0, 0.35, 3], "look_at": [0, 0, -2],
                             "fov": 40}],
                "lights": [{"type": "sun", "direction": [0, -0.35, 1], "irradiance": 3,
                            "angular_diameter": 2},
                           {"type": "environment", "radiance": 0.2}],
                "materials": {"metal": {
                    "bsdf": {"type": "gltf_pbr", "base_color": [0.9, 0.9, 0.9], "metallic": 1,
                             "roughness": 0.2},
                    "detail": [{"type": "normal_map", "texture": {"texture": normal_map},
                                "filtering": filtering}]}},
                "objects": [{"shape": "plane", "size": 8, "uv_scale": 16, "material": "metal"}]}

    panels = [panel("reference: 1024 spp, point lookups", lambda s: plane(s, "none"),
                    ["--texture-filter", "point"], spp=1024)]
    panels += [panel(f"4 spp, filtering {f}", lambda s, f=f: plane(s, f), spp=4)
               for f in ("none", "toksvig", "lean")]
    mosaic(panels, 2, os.path.join(args.out, "normal-filtering.png"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sets = ["parallax", "displacement", "normal", "filtering"]
    parser.add_argument("sets", nargs="*", default=sets, choices=sets)
    parser.add_argument("--relief", default=os.path.join(ROOT, "build/tools/relief"))
    parser.add_argument("--spp", type=int, default=32)
    parser.add_argument("--out", default=os.path.join(ROOT, "docs", "images"))
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for which in args.sets:
        # The filtering scene is built in code; its panels are rendered from beside BRICK_WALL.
        scene_path = {"parallax": PARALLAX, "displacement": DISPLACEMENT,
                      "normal": BRICK_WALL, "filtering": BRICK_WALL}[which]
        with tempfile.TemporaryDirectory() as work, tempfile.TemporaryDirectory() as assets:
            def panel(label, change=lambda s: s, extra=(), scene_path=scene_path, work=work,
                      spp=None):
                return render_panel(args, scene_path, label, change, list(extra), work, spp)

            if which == "filtering":
                filtering_pictures(args, panel, assets)
            else:
                {"parallax": parallax_pictures, "displacement": displacement_pictures,
                 "normal": normal_pictures}[which](args, panel)


if __name__ == "__main__":
    main()
