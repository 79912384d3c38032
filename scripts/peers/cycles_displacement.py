# Renders scenes/bench/bricks_image_plane.json's displaced brick plane with Blender Cycles: the same
# 2 m plane and uvs, the same height image (ambientCG Bricks061, Non-Color, cubic interpolation),
# Displacement node with the same midlevel and scale (Blender's convention is Relief's: P + (h -
# midlevel) scale N), true displacement by adaptive subdivision (experimental feature set) diced
# at 1 pixel, the same camera, sun, sky, Lambert material, resolution, samples and bounces.
# Writes a linear EXR and prints time and Cycles' peak memory.
#   blender -b --factory-startup -P scripts/peers/cycles_displacement.py -- OUT.exr SPP THREADS [SEED [DICING_PX]]
# Relief is +Y up, Blender +Z up: Relief (x, y, z) is Blender (x, -z, y).
import json
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from relief_blender import add_camera, add_lights, scene_file_path, setup_cycles  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
out, spp, threads = args[0], int(args[1]), int(args[2])
seed = int(args[3]) if len(args) > 3 else 0
dicing = float(args[4]) if len(args) > 4 else 1.0  # Cycles' dicing rate in pixels
root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
scene_path = os.path.join("scenes", "bench", "bricks_image_plane.json")
with open(os.path.join(root, scene_path)) as f:
    spec = json.load(f)
detail = spec["materials"]["bricks"]["detail"][0]
height_path = scene_file_path(os.path.join(root, scene_path), detail["height"]["texture"])


scene = setup_cycles(spec, out, spp, threads, seed, "EXPERIMENTAL")  # adaptive subdivision
scene.cycles.dicing_rate = dicing
scene.cycles.max_subdivisions = 12

material = bpy.data.materials.new("bricks")
material.use_nodes = True
material.cycles.displacement_method = "DISPLACEMENT"
nodes, links = material.node_tree.nodes, material.node_tree.links
nodes.remove(nodes["Principled BSDF"])
diffuse = nodes.new("ShaderNodeBsdfDiffuse")
r = spec["materials"]["bricks"]["bsdf"]["reflectance"]
diffuse.inputs["Color"].default_value = (r, r, r, 1.0)
links.new(diffuse.outputs["BSDF"], nodes["Material Output"].inputs["Surface"])
image = nodes.new("ShaderNodeTexImage")
image.image = bpy.data.images.load(height_path)
image.image.colorspace_settings.name = "Non-Color"
image.interpolation = "Cubic"
displacement = nodes.new("ShaderNodeDisplacement")
displacement.inputs["Midlevel"].default_value = detail.get("midlevel", 0.5)
displacement.inputs["Scale"].default_value = detail["scale"]
links.new(image.outputs["Color"], displacement.inputs["Height"])
links.new(displacement.outputs["Displacement"], nodes["Material Output"].inputs["Displacement"])

# The plane: Blender's default 2 m plane has Relief's uvs (u along +x, image top at Relief -z).
bpy.ops.mesh.primitive_plane_add(size=2.0)
plane = bpy.context.active_object
plane.data.materials.append(material)
# Smooth shading (interpolated normals of the displaced micro-polygons, as Relief shades with the
# height field's normals); on this scene it changes Cycles' image by less than its noise.
bpy.ops.object.shade_smooth()
modifier = plane.modifiers.new("subdivision", "SUBSURF")
modifier.subdivision_type = "SIMPLE"
plane.cycles.use_adaptive_subdivision = True

add_camera(scene, spec["cameras"][0])
add_lights(scene, spec, scene_path)

start = time.time()
bpy.ops.render.render(write_still=True)
print("CYCLES_DISPLACEMENT seconds=%.3f" % (time.time() - start))
