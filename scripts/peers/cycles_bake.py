# Blender Cycles' tangent-space normal bake, "Selected to Active", for scripts/peers/compare_bake.sh.
#
#   blender -b --factory-startup -P cycles_bake.py -- HIGH.gltf LOW.gltf OUT.ppm SIZE EXTRUSION
#       MAX_DISTANCE SAMPLES THREADS
#
# Imports both glTF files (Blender's importer: custom split normals from NORMAL, uvs with v
# flipped to Blender's bottom-up convention), gives LOW a material whose active Image Texture node
# is a SIZE x SIZE float image, and bakes NORMAL in TANGENT space (+X +Y +Z: OpenGL, as glTF)
# from HIGH onto it, with cage extrusion EXTRUSION and max ray distance MAX_DISTANCE: rays start
# EXTRUSION outside LOW along its smooth normals and look inwards, as Relief's cage does.
# Blender's tangents are its own MikkTSpace of the imported mesh. The image is written as a 16-bit
# PPM (top row first, as glTF's uv (0, 0)), the margin (dilation) 16 px by extension.
import os
import sys

import bpy
import numpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from relief_blender import import_gltf  # noqa: E402

high_path, low_path, out, size, extrusion, max_distance, samples, threads = sys.argv[
    sys.argv.index("--") + 1:]
size, samples, threads = int(size), int(samples), int(threads)
extrusion, max_distance = float(extrusion), float(max_distance)

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = samples
# Debian's Blender is built without OpenImageDenoise: with denoising on (the default) Cycles
# stops before the first sample and the bake is an image of zero normals. (Not setup_cycles:
# its render settings, bounces and clamping among them, move the bake's figures by a few %.)
scene.cycles.use_denoising = False
scene.cycles.use_adaptive_sampling = False
scene.render.threads_mode = "FIXED"
scene.render.threads = threads


def import_mesh(path):
    before = set(bpy.data.objects)
    import_gltf(path)
    objects = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    if len(objects) != 1:
        sys.exit(f"cycles_bake.py: {path}: expected one mesh object, got {len(objects)}")
    return objects[0]


high = import_mesh(high_path)
low = import_mesh(low_path)

image = bpy.data.images.new("baked", width=size, height=size, float_buffer=True, alpha=False)
image.colorspace_settings.name = "Non-Color"
material = bpy.data.materials.new("bake target")
material.use_nodes = True
node = material.node_tree.nodes.new("ShaderNodeTexImage")
node.image = image
node.select = True
material.node_tree.nodes.active = node
low.data.materials.clear()
low.data.materials.append(material)

bpy.ops.object.select_all(action="DESELECT")
high.select_set(True)
low.select_set(True)
bpy.context.view_layer.objects.active = low
bake = scene.render.bake
bake.use_selected_to_active = True
bake.cage_extrusion = extrusion
bake.max_ray_distance = max_distance
bake.normal_space = "TANGENT"
bake.normal_r, bake.normal_g, bake.normal_b = "POS_X", "POS_Y", "POS_Z"
bake.margin = 16
bake.margin_type = "EXTEND"
bpy.ops.object.bake(type="NORMAL")

# The pixels as baked (no colour management), bottom row first in Blender: written top row first
# as a 16-bit binary PPM.
pixels = numpy.array(image.pixels[:], dtype=numpy.float64).reshape(size, size, 4)[::-1, :, :3]
with open(out, "wb") as f:
    f.write(b"P6\n%d %d\n65535\n" % (size, size))
    f.write(numpy.round(numpy.clip(pixels, 0, 1) * 65535).astype(">u2").tobytes())
print(f"cycles_bake.py: wrote {out}")
