# Renders Relief's benchmark scenes (scenes/bench/flat.json, dense.json) with Blender Cycles on
# the CPU, same geometry, camera, lights, resolution, samples and path depth, and prints the
# render time. Run: blender -b --factory-startup -P scripts/peers/cycles_bench.py -- dense
# Relief is +Y up, Blender +Z up: Relief (x, y, z) is Blender (x, -z, y).
import json
import os
import sys
import tempfile
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from relief_blender import add_camera, add_lights, to_blender  # noqa: E402

kind = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "dense"
threads = int(sys.argv[sys.argv.index("--") + 2]) if len(sys.argv) > sys.argv.index("--") + 2 else 2
resolution = 1000 if kind == "dense" else 1
root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
scene_path = os.path.join("scenes", "bench", kind + ".json")
with open(os.path.join(root, scene_path)) as f:
    spec = json.load(f)  # its camera, lights and path depth

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 16
scene.cycles.use_adaptive_sampling = False
scene.cycles.use_denoising = False
# Path depth: Relief's max_depth counts scattering events, 1 = direct light only; Cycles'
# max_bounces counts bounces after the first hit, 0 = direct light only. Relief's max_depth N
# is Cycles' max_bounces N - 1 (with N in both, Cycles' image was up to 6 % brighter where
# light arrives after many bounces, under the sphere of flat.json: scripts/peers/compare_image.sh).
bounces = spec["render"]["max_depth"] - 1
scene.cycles.max_bounces = bounces
scene.cycles.diffuse_bounces = bounces
scene.cycles.glossy_bounces = bounces
scene.cycles.transmission_bounces = bounces
scene.cycles.transparent_max_bounces = bounces
scene.cycles.caustics_reflective = True
scene.cycles.sample_clamp_indirect = 0.0
scene.render.threads_mode = "FIXED"
scene.render.threads = threads
scene.render.resolution_x = 512
scene.render.resolution_y = 512
scene.render.resolution_percentage = 100
scene.render.filepath = os.path.join(tempfile.gettempdir(), "relief-cycles-%s.png" % kind)

material = bpy.data.materials.new("white")
material.use_nodes = True
bsdf = material.node_tree.nodes["Principled BSDF"]
material.node_tree.nodes.remove(bsdf)
diffuse = material.node_tree.nodes.new("ShaderNodeBsdfDiffuse")
diffuse.inputs["Color"].default_value = (0.8, 0.8, 0.8, 1.0)
material.node_tree.links.new(diffuse.outputs["BSDF"],
                             material.node_tree.nodes["Material Output"].inputs["Surface"])

# Floor: size 8, resolution x resolution quads (two triangles each), like the Relief plane.
bpy.ops.mesh.primitive_grid_add(x_subdivisions=resolution, y_subdivisions=resolution, size=8)
floor = bpy.context.active_object
if len(floor.data.polygons) != resolution * resolution:  # older Blender counted vertices
    bpy.ops.object.delete()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=resolution + 1, y_subdivisions=resolution + 1, size=8)
    floor = bpy.context.active_object
floor.data.materials.append(material)
# Sphere: radius 1 at (0, 1, 0), 64 segments and 32 rings, like Relief's resolution 64.
bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=1.0, location=to_blender((0, 1, 0)))
sphere = bpy.context.active_object
bpy.ops.object.shade_smooth()
sphere.data.materials.append(material)

add_camera(scene, spec["cameras"][0])
add_lights(scene, spec, scene_path)

triangles = sum(len(p.vertices) - 2 for o in (floor, sphere) for p in o.data.polygons)
start = time.time()
bpy.ops.render.render(write_still=True)
seconds = time.time() - start
print("CYCLES_BENCH scene=%s triangles=%d threads=%d seconds=%.3f" % (kind, triangles, threads, seconds))
