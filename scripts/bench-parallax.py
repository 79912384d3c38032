#!/usr/bin/env python3
"""The cost of parallax occlusion mapping against normal mapping, by step count, in one run.

For each scene, renders --detail normal and then POM with min_steps = max_steps = N for N in
--steps (a variant of the scene whose bump_map heights become parallax heights with those step
counts), each --repeat times interleaved, and prints the fastest render time of each (the summary
line's "in X s", which excludes loading) and its ratio to normal mapping as a Markdown table.

  scripts/bench-parallax.py [--relief build/tools/relief] [--spp 16] [--steps 8 16 32 64]

scenes/bricks.json needs the shared ambientCG textures and is skipped (said so) without them.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = [
    ("scenes/brick_wall.json", "procedural bricks (exact pattern)"),
    ("scenes/bricks.json", "ambientCG Bricks061 1K height image (B-spline)"),
]


def pom_variant(scene, steps):
    """The scene with every bump_map replaced by a parallax of the same height, POM, N steps."""
    for material in scene["materials"].values():
        detail = material.get("detail", [])
        for i, d in enumerate(detail):
            if d.get("type") == "bump_map":
                p = {k: v for k, v in d.items() if k not in ("step", "strength")}
                p.update({"type": "parallax", "method": "pom", "min_steps": steps,
                          "max_steps": steps})
                detail[i] = p
    scene["render"]["detail"] = "pom"
    return scene


def render_seconds(relief, scene_path, args, extra):
    out = os.path.join(tempfile.gettempdir(), "relief-bench-parallax.exr")
    cmd = [relief, "render", scene_path, "-o", out, "--spp", str(args.spp)] + extra
    result = subprocess.run(cmd, capture_output=True, text=True, check=True)
    m = re.search(r"rendered .* in ([0-9.]+) s", result.stdout + result.stderr)
    if not m:
        sys.exit("no summary line from: " + " ".join(cmd))
    return float(m.group(1))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--relief", default=os.path.join(ROOT, "build/tools/relief"))
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--steps", type=int, nargs="+", default=[8, 16, 32, 64])
    args = parser.parse_args()

    for rel, what in SCENES:
        path = os.path.join(ROOT, rel)
        with open(path) as f:
            scene = json.load(f)
        if "ambientCG" in json.dumps(scene) and not os.path.isdir(
                os.path.join(ROOT, "..", "shared", "data", "textures")):
            print(f"skipped {rel}: needs ../shared/data/textures")
            continue
        variants = {}
        for n in args.steps:
            # Beside the original, so that its relative texture paths still resolve.
            fd, vpath = tempfile.mkstemp(prefix=".bench-pom-", suffix=".json",
                                         dir=os.path.dirname(path))
            with os.fdopen(fd, "w") as f:
                json.dump(pom_variant(json.loads(json.dumps(scene)), n), f)
            variants[n] = vpath
        try:
            best = {}
            for _ in range(args.repeat):
                t = render_seconds(args.relief, path, args, ["--detail", "normal"])
                best["normal"] = min(best.get("normal", t), t)
                for n, vpath in variants.items():
                    t = render_seconds(args.relief, vpath, args, [])
                    best[n] = min(best.get(n, t), t)
        finally:
            for vpath in variants.values():
                os.unlink(vpath)
        print(f"\n{rel}: {what}, {args.spp} spp, fastest of {args.repeat}\n")
        print("| technique | render s | relative to normal mapping |")
        print("|---|---|---|")
        print(f"| normal map | {best['normal']:.2f} | 1.00 |")
        for n in args.steps:
            print(f"| POM, {n} steps | {best[n]:.2f} | {best[n] / best['normal']:.2f} |")


if __name__ == "__main__":
    main()
