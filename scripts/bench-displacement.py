#!/usr/bin/env python3
"""Displacement cost by method and level, side by side in one run.

Renders scenes/bench/bricks_plane.json (2 m brick plane, 512 x 512, 16 spp) with every
--methods x --levels combination (uniform tessellation), each --repeat times interleaved, and
prints a Markdown table of the fastest run. The columns are:
- micro-triangles;
- tessellation seconds and Embree BVH build seconds;
- Relief's vertex data and Embree's memory (its memory monitor), in total and per
  micro-triangle;
- render seconds, and render seconds per million samples.

  scripts/bench-displacement.py [--relief build/tools/relief] [--levels 204 408 816 1632]
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(ROOT, "scenes", "bench", "bricks_plane.json")


def run(relief, path, threads):
    out = os.path.join(tempfile.gettempdir(), "relief-bench-displacement.exr")
    cmd = [relief, "render", path, "-o", out, "--no-png"]
    if threads:
        cmd += ["--threads", str(threads)]
    r = subprocess.run(cmd, capture_output=True, text=True, check=True)
    text = r.stdout + r.stderr
    render = re.search(r"rendered .* in ([0-9.]+) s \(BVH ([0-9.]+) s.*: ([0-9.]+) M samples", text)
    disp = re.search(r"displacement .*: ([0-9.]+) M micro-triangles.*?, ([0-9.]+) s, ([0-9.]+) MiB "
                     r"of vertex data.*BVH [0-9.]+ s, ([0-9.]+) MiB \(Embree\)", text)
    if not render or not disp:
        sys.exit("unexpected output from " + " ".join(cmd) + ":\n" + text)
    return {"render": float(render.group(1)), "bvh": float(render.group(2)),
            "samples": float(render.group(3)), "micro": float(disp.group(1)),
            "tess": float(disp.group(2)), "relief_mib": float(disp.group(3)),
            "embree_mib": float(disp.group(4))}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--relief", default=os.path.join(ROOT, "build/tools/relief"))
    parser.add_argument("--methods", nargs="+", default=["tessellate", "embree_grid"])
    parser.add_argument("--levels", type=int, nargs="+", default=[204, 408, 816, 1632])
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--threads", type=int, default=0)
    args = parser.parse_args()
    with open(SCENE) as f:
        base = json.load(f)
    variants = {}
    try:
        for method in args.methods:
            for level in args.levels:
                scene = json.loads(json.dumps(base))
                d = scene["materials"]["bricks"]["detail"][0]
                d["method"] = method
                d["level"] = level
                fd, path = tempfile.mkstemp(prefix=".bench-disp-", suffix=".json",
                                            dir=os.path.dirname(SCENE))
                with os.fdopen(fd, "w") as f:
                    json.dump(scene, f)
                variants[(method, level)] = path
        best = {}
        for _ in range(args.repeat):
            for key, path in variants.items():
                r = run(args.relief, path, args.threads)
                if key not in best:
                    best[key] = r
                else:
                    for k in ("render", "bvh", "tess"):
                        best[key][k] = min(best[key][k], r[k])
    finally:
        for path in variants.values():
            os.unlink(path)
    print("| method | level | micro-triangles | tessellation s | BVH s | Relief MiB | Embree MiB "
          "| bytes / micro-triangle (Relief + Embree) | render s | s per M samples |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (method, level), r in best.items():
        per = (r["relief_mib"] + r["embree_mib"]) * 1024 * 1024 / (r["micro"] * 1e6)
        print(f"| {method} | {level} | {r['micro']:.2f} M | {r['tess']:.2f} | {r['bvh']:.2f} | "
              f"{r['relief_mib']:.0f} | {r['embree_mib']:.0f} | {per:.0f} | {r['render']:.2f} | "
              f"{r['render'] / r['samples']:.3f} |")


if __name__ == "__main__":
    main()
