# Renders a glTF asset with Blender Cycles as scripts/peers/compare_normal_tangent.sh needs it:
# imported by Blender's glTF importer (which builds each normalTexture as an Image Texture, Non-
# Color, into a tangent-space Normal Map node on the uv map, with Blender's MikkTSpace tangents),
# every material replaced by a Diffuse BSDF of reflectance R that keeps the material's Normal Map
# node, the normal image looked up with Linear interpolation, with the camera and lights of the
# Relief scene file SCENE (its first camera), no world (black), a 1-pixel box filter, SPP samples
# and SEED. Blender 3.4 applies its valid-reflection fix and its bump shadowing term (Chiang et
# al. 2019) to these diffuse closures.
#   blender -b --factory-startup -P scripts/peers/cycles_gltf_lambert.py -- SCENE GLTF R OUT.exr SPP THREADS SEED
import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from relief_blender import add_camera, add_lights, import_gltf, setup_cycles  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
scene_path, gltf, reflectance, out = args[0], args[1], float(args[2]), args[3]
spp, threads, seed = int(args[4]), int(args[5]), int(args[6])
with open(scene_path) as f:
    spec = json.load(f)

scene = setup_cycles(spec, out, spp, threads, seed)

import_gltf(gltf)
for material in bpy.data.materials:
    if not material.use_nodes:
        continue
    nodes, links = material.node_tree.nodes, material.node_tree.links
    output = next((n for n in nodes if n.type == "OUTPUT_MATERIAL"), None)
    if output is None:
        continue
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (reflectance, reflectance, reflectance, 1.0)
    for normal_map in (n for n in nodes if n.type == "NORMAL_MAP"):
        links.new(normal_map.outputs["Normal"], diffuse.inputs["Normal"])
        for link in normal_map.inputs["Color"].links:
            if link.from_node.type == "TEX_IMAGE":
                link.from_node.interpolation = "Linear"
    links.new(diffuse.outputs["BSDF"], output.inputs["Surface"])

add_camera(scene, spec["cameras"][0])
add_lights(scene, spec, scene_path)
bpy.ops.render.render(write_still=True)
