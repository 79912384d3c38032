# Renders a Relief scene file whose objects are glTF assets with Blender Cycles, for the
# timing columns of `relief bench --suite`: each asset through Blender's glTF importer (its
# materials as the importer builds them: Principled BSDF, base colour, metallic-roughness and
# normal textures, the normal map in a tangent-space Normal Map node), every image looked up
# with Linear interpolation (Relief's texture_filter point), the scene's camera, lights,
# resolution and bounces, a 1-pixel box filter, SPP samples, no adaptive sampling, no
# denoising. Cycles prints its progress with the elapsed time; the suite reads the sampling
# time from the "Sample 0/N" and "Sample N/N" lines.
#   blender -b --factory-startup -P scripts/peers/cycles_gltf_bench.py -- SCENE OUT.exr SPP THREADS SEED
import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from relief_blender import add_camera, add_lights, import_gltf, scene_file_path, setup_cycles  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
scene_path, out, spp, threads, seed = args[0], args[1], int(args[2]), int(args[3]), int(args[4])
with open(scene_path) as f:
    spec = json.load(f)
scene = setup_cycles(spec, out, spp, threads, seed)
for k, obj in enumerate(spec["objects"]):
    if "gltf" not in obj or "transform" in obj:
        sys.exit("%s: objects[%d]: only untransformed glTF objects are supported here" %
                 (scene_path, k))
    import_gltf(scene_file_path(scene_path, obj["gltf"]))
for material in bpy.data.materials:
    if material.use_nodes:
        for node in material.node_tree.nodes:
            if node.type == "TEX_IMAGE":
                node.interpolation = "Linear"
add_camera(scene, spec["cameras"][0])
add_lights(scene, spec, scene_path)
bpy.ops.render.render(write_still=True)
