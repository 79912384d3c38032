"""tests/schema/validate_scenes.py RELIEF SOURCE_DIR: `relief schema` against the scene loader.

- The schema is a valid draft 2020-12 schema.
- Every scene file shipped in scenes/ validates against it.
- What the loader refuses, the schema refuses too (a mutation of a shipped scene each: unknown
  keys at three levels, a plugin parameter out of its range, a wrong type, an unknown shape,
  light and plugin), and a file naming the schema with "$schema" renders.
Exit 0 when all hold; prints each failure and exits 1 otherwise.
"""
import copy
import glob
import json
import os
import subprocess
import sys
import tempfile

import jsonschema

relief, source = sys.argv[1], sys.argv[2]
schema = json.loads(subprocess.run([relief, "schema"], check=True, capture_output=True,
                                   text=True).stdout)
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)
failures = []

scenes = sorted(glob.glob(os.path.join(source, "scenes", "**", "*.json"), recursive=True))
assert len(scenes) >= 10, scenes
for path in scenes:
    with open(path) as f:
        scene = json.load(f)
    errors = sorted(validator.iter_errors(scene), key=lambda e: list(e.path))
    for e in errors[:3]:
        failures.append(f"{os.path.relpath(path, source)}: {'/'.join(map(str, e.path))}: {e.message[:200]}")

with open(os.path.join(source, "scenes", "demo.json")) as f:
    demo = json.load(f)


def mutated(change):
    scene = copy.deepcopy(demo)
    change(scene)
    return scene


refused = {
    "an unknown top-level key": lambda s: s.update(colour="red"),
    "an unknown render key": lambda s: s["render"].update(samples=4),
    "an unknown object key": lambda s: s["objects"][0].update(colour="red"),
    "a parameter out of its range": lambda s: s["materials"]["clay"]["bsdf"].update(reflectance=[1.5, 0, 0]),
    "an unknown parameter": lambda s: s["materials"]["clay"]["bsdf"].update(colour=[1, 0, 0]),
    "a wrong type": lambda s: s["render"].update(width="wide"),
    "an unknown shape": lambda s: s["objects"][0].update(shape="torus"),
    "an unknown light": lambda s: s["lights"][0].update(type="laser"),
    "an unknown BSDF": lambda s: s["materials"]["clay"]["bsdf"].update(type="velvet"),
    "an unknown detail plugin": lambda s: s["materials"]["clay"].update(detail=[{"type": "wrinkles"}]),
    "a version other than 1": lambda s: s.update(version=2),
}
with tempfile.TemporaryDirectory() as tmp:
    for what, change in refused.items():
        scene = mutated(change)
        path = os.path.join(tmp, "scene.json")
        with open(path, "w") as f:
            json.dump(scene, f)
        loaded = subprocess.run([relief, "render", path, "-o", os.path.join(tmp, "x.exr"), "-q",
                                 "--width", "4", "--height", "3", "--spp", "1"],
                                capture_output=True, text=True)
        if loaded.returncode != 2:
            failures.append(f"{what}: the loader accepted it (exit {loaded.returncode})")
        if validator.is_valid(scene):
            failures.append(f"{what}: the schema accepts what the loader refuses")
    named = mutated(lambda s: s.update({"$schema": "relief-scene.schema.json"}))
    path = os.path.join(tmp, "named.json")
    with open(path, "w") as f:
        json.dump(named, f)
    r = subprocess.run([relief, "render", path, "-o", os.path.join(tmp, "n.exr"), "-q", "--width",
                        "4", "--height", "3", "--spp", "1"], capture_output=True, text=True)
    if r.returncode != 0:
        failures.append(f"a scene naming its schema does not render: {r.stderr.strip()}")
    if not validator.is_valid(named):
        failures.append("a scene naming its schema does not validate")

for f in failures:
    print("validate_scenes: FAILED:", f)
print(f"validate_scenes: {len(scenes)} scenes, {len(refused)} refusals, {len(failures)} failures")
sys.exit(1 if failures else 0)
