# Renders the brick plane of scripts/peers/compare_detail.sh with Blender Cycles in one detail
# mode, the way Cycles users build each technique:
#   none          a Diffuse BSDF on the plane
#   normal        Image Texture (the normal_map's image, Non-Color, Linear) -> Normal Map node
#                 (tangent space, the uv map's tangents) -> the BSDF's Normal
#   bump          Image Texture (the height image, Non-Color, Linear) -> Bump node (Distance =
#                 the height's scale, Strength 1) -> the BSDF's Normal
#   displacement  the height image (Cubic) -> Displacement node (midlevel, scale) -> Material
#                 Output's Displacement, adaptive subdivision diced at DICING_PX (experimental)
# from the Relief scene file SCENE (written by compare_detail.sh: a `plane` of `size`, one
# `diffuse` material whose detail stack holds a `displacement` with an image height and a
# `normal_map` with an image), with its camera CAMERA (a name), lights, resolution and bounces,
# a 1-pixel box filter, SPP samples and SEED. Writes a linear float EXR.
#   blender -b --factory-startup -P scripts/peers/cycles_detail.py -- SCENE MODE CAMERA OUT.exr SPP THREADS SEED [DICING_PX]
# Blender 3.4 applies its valid-reflection fix (ensure_valid_reflection) to every BSDF's normal,
# and its bump shadowing term (Chiang et al. 2019) to diffuse closures whose normal differs from
# the smooth one: Relief's `bend` policy and `terminator: chiang` on diffuse are those.
import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from relief_blender import add_camera, add_lights, scene_file_path, setup_cycles  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
scene_path, mode, camera_name, out = args[0], args[1], args[2], args[3]
spp, threads, seed = int(args[4]), int(args[5]), int(args[6])
dicing = float(args[7]) if len(args) > 7 else 0.5
with open(scene_path) as f:
    spec = json.load(f)
material_spec = next(iter(spec["materials"].values()))
details = {d["type"]: d for d in material_spec["detail"]}
height = details["displacement"]
plane_spec = spec["objects"][0]

scene = setup_cycles(spec, out, spp, threads, seed,
                     "EXPERIMENTAL" if mode == "displacement" else "SUPPORTED")
scene.cycles.dicing_rate = dicing
scene.cycles.max_subdivisions = 12

material = bpy.data.materials.new("bricks")
material.use_nodes = True
material.cycles.displacement_method = "DISPLACEMENT" if mode == "displacement" else "BUMP"
nodes, links = material.node_tree.nodes, material.node_tree.links
nodes.remove(nodes["Principled BSDF"])
diffuse = nodes.new("ShaderNodeBsdfDiffuse")
r = material_spec["bsdf"]["reflectance"]
diffuse.inputs["Color"].default_value = (r, r, r, 1.0)
links.new(diffuse.outputs["BSDF"], nodes["Material Output"].inputs["Surface"])


def image_node(path, interpolation):
    node = nodes.new("ShaderNodeTexImage")
    # As Relief reads it (Blender's working folder is its own).
    node.image = bpy.data.images.load(scene_file_path(scene_path, path))
    node.image.colorspace_settings.name = "Non-Color"
    node.interpolation = interpolation
    return node


if mode == "normal":
    image = image_node(details["normal_map"]["texture"]["texture"], "Linear")
    normal_map = nodes.new("ShaderNodeNormalMap")
    normal_map.space = "TANGENT"
    normal_map.uv_map = "UVMap"
    links.new(image.outputs["Color"], normal_map.inputs["Color"])
    links.new(normal_map.outputs["Normal"], diffuse.inputs["Normal"])
elif mode == "bump":
    image = image_node(height["height"]["texture"], "Linear")
    bump = nodes.new("ShaderNodeBump")
    bump.inputs["Strength"].default_value = 1.0
    bump.inputs["Distance"].default_value = height["scale"]
    links.new(image.outputs["Color"], bump.inputs["Height"])
    links.new(bump.outputs["Normal"], diffuse.inputs["Normal"])
elif mode == "displacement":
    image = image_node(height["height"]["texture"], "Cubic")
    displacement = nodes.new("ShaderNodeDisplacement")
    displacement.inputs["Midlevel"].default_value = height.get("midlevel", 0.5)
    displacement.inputs["Scale"].default_value = height["scale"]
    links.new(image.outputs["Color"], displacement.inputs["Height"])
    links.new(displacement.outputs["Displacement"], nodes["Material Output"].inputs["Displacement"])
elif mode != "none":
    sys.exit("%s: mode %s: expected none, normal, bump or displacement" % (scene_path, mode))

# Blender's default plane of that size has Relief's uvs (u along +x, image top at Relief -z).
bpy.ops.mesh.primitive_plane_add(size=plane_spec["size"])
plane = bpy.context.active_object
plane.data.materials.append(material)
bpy.ops.object.shade_smooth()
if mode == "displacement":
    modifier = plane.modifiers.new("subdivision", "SUBSURF")
    modifier.subdivision_type = "SIMPLE"
    plane.cycles.use_adaptive_subdivision = True

cameras = [c for c in spec["cameras"] if c["name"] == camera_name]
if not cameras:
    sys.exit("%s: no camera named %s" % (scene_path, camera_name))
add_camera(scene, cameras[0])
add_lights(scene, spec, scene_path)

bpy.ops.render.render(write_still=True)
