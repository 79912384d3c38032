#!/usr/bin/env python3
"""Renders scenes/sprite.json with the point light at four positions (and once without the
normal map) and puts the five images side by side in OUT (default out/sprite-lights.png).
Usage: python3 scenes/sprite/render_lights.py [relief binary] [OUT]"""
import json, os, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
relief = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build/tools/relief")
out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "out/sprite-lights.png")
scene_path = os.path.join(ROOT, "scenes/sprite.json")
scene = json.load(open(scene_path))
positions = [[-0.45, 0.45, 0.35], [0.45, 0.45, 0.35], [0.45, -0.45, 0.35], [-0.45, -0.45, 0.35]]
images = []
with tempfile.TemporaryDirectory() as tmp:
    for k, p in enumerate(positions + [positions[0]]):
        scene["lights"][0]["position"] = p
        variant = os.path.join(os.path.dirname(scene_path), ".sprite-variant.json")
        with open(variant, "w") as f:
            json.dump(scene, f)
        exr = os.path.join(tmp, f"light{k}.exr")
        extra = ["--detail", "none"] if k == len(positions) else []
        subprocess.run([relief, "render", variant, "-o", exr, "-q"] + extra, check=True)
        os.remove(variant)
        images.append(exr[:-4] + ".png")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    subprocess.run(["oiiotool", "--nosoftwareattrib"] + images + ["--mosaic", f"{len(images)}x1", "--resize",
                                            f"{240 * len(images)}x240", "-o", out], check=True)
print("wrote", out)
