# scripts/peers/blender_roundtrip.py OUT SPP THREADS (run by blender -b -P): a scene built in
# Blender 3.4 as a user builds one, rendered by Cycles and exported to glTF for Relief
# (scripts/peers/compare_roundtrip.sh):
#  - a 4 x 4 m floor whose base colour is a checker image tiled 4 x 4 through a Mapping node
#    (the exporter writes KHR_texture_transform and marks it required) times a colour
#    attribute (exported as COLOR_0, which glTF multiplies into the base colour);
#  - a sun (3 W/m^2) and a point light (150 W), which the exporter writes in lux and candela;
#  - a camera, a black world, 4 bounces, a 1-pixel box filter (relief_blender.setup_cycles).
# Writes OUT/cycles.exr, OUT/scene.gltf (+ .bin, checker.png) and OUT/settings.txt (the size).
# Then: relief render OUT/scene.gltf -o OUT/relief.exr --width 320 --height 240 --spp 32
# --max-depth 4 --filter box --texture-filter point. The exported lights (2049 lux, 8152.7 cd)
# come back as exactly 3 W/m^2 and 150 W / 4 pi W/sr, the tiling matches and COLOR_0 shades the
# corners; the means agree within 2-9 % (the two materials differ: Principled against glTF's BRDF).
import math
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import relief_blender  # noqa: E402

out, spp, threads = sys.argv[sys.argv.index("--") + 1:][:3]
spp, threads = int(spp), int(threads)
os.makedirs(out, exist_ok=True)
spec = {"render": {"width": 320, "height": 240, "max_depth": 4}}
scene = relief_blender.setup_cycles(spec, os.path.join(out, "cycles.exr"), spp, threads, 1)
scene.world = bpy.data.worlds.new("black")
scene.world.use_nodes = True
scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0

# The checker image: 8 x 8 squares of 16 x 16 texels, saved beside the export. Squares many
# texels wide: Cycles interpolates 8-bit sRGB textures before decoding them and Relief after
# (linear, as filtering should be), which darkens Cycles' blend between two texels; here only
# the squares' edges blend.
size, square = 128, 16
image = bpy.data.images.new("checker", size, size, alpha=False)
pixels = []
for y in range(size):
    for x in range(size):
        c = (0.9, 0.9, 0.9) if (x // square + y // square) % 2 == 0 else (0.2, 0.35, 0.6)
        pixels += [c[0], c[1], c[2], 1.0]
image.pixels = pixels
image.filepath_raw = os.path.join(out, "checker.png")
image.file_format = "PNG"
image.save()

bpy.ops.mesh.primitive_plane_add(size=4.0)
floor = bpy.context.active_object
mesh = floor.data
colours = mesh.color_attributes.new("Col", "FLOAT_COLOR", "POINT")
corner = {(-2.0, -2.0): (1.0, 0.6, 0.6), (2.0, -2.0): (0.6, 1.0, 0.6),
          (2.0, 2.0): (0.6, 0.6, 1.0), (-2.0, 2.0): (1.0, 1.0, 1.0)}
for v in mesh.vertices:
    colours.data[v.index].color = (*corner[(round(v.co.x), round(v.co.y))], 1.0)

material = bpy.data.materials.new("floor")
material.use_nodes = True
nodes, links = material.node_tree.nodes, material.node_tree.links
bsdf = nodes["Principled BSDF"]
bsdf.inputs["Roughness"].default_value = 1.0
bsdf.inputs["Metallic"].default_value = 0.0
coords = nodes.new("ShaderNodeTexCoord")
mapping = nodes.new("ShaderNodeMapping")
mapping.inputs["Scale"].default_value = (4.0, 4.0, 1.0)
texture = nodes.new("ShaderNodeTexImage")
texture.image = image
texture.interpolation = "Linear"
attribute = nodes.new("ShaderNodeVertexColor")
attribute.layer_name = "Col"
multiply = nodes.new("ShaderNodeMixRGB")
multiply.blend_type = "MULTIPLY"
multiply.inputs["Fac"].default_value = 1.0
links.new(coords.outputs["UV"], mapping.inputs["Vector"])
links.new(mapping.outputs["Vector"], texture.inputs["Vector"])
links.new(texture.outputs["Color"], multiply.inputs["Color1"])
links.new(attribute.outputs["Color"], multiply.inputs["Color2"])
links.new(multiply.outputs["Color"], bsdf.inputs["Base Color"])
mesh.materials.append(material)

sun_data = bpy.data.lights.new("sun", "SUN")
sun_data.energy = 3.0
sun_data.angle = math.radians(0.53)
sun = bpy.data.objects.new("sun", sun_data)
scene.collection.objects.link(sun)
sun.rotation_euler = (math.radians(40.0), 0.0, math.radians(30.0))
point_data = bpy.data.lights.new("bulb", "POINT")
point_data.energy = 150.0
point_data.shadow_soft_size = 0.0
point = bpy.data.objects.new("bulb", point_data)
scene.collection.objects.link(point)
point.location = (-1.0, 0.5, 1.5)

camera_data = bpy.data.cameras.new("camera")
camera_data.sensor_fit = "VERTICAL"
camera_data.angle = math.radians(50.0)
camera = bpy.data.objects.new("camera", camera_data)
scene.collection.objects.link(camera)
camera.location = (0.0, -4.5, 3.0)
camera.rotation_euler = (math.radians(58.0), 0.0, 0.0)
scene.camera = camera

bpy.ops.render.render(write_still=True)
bpy.ops.export_scene.gltf(filepath=os.path.join(out, "scene.gltf"), export_format="GLTF_SEPARATE",
                          export_cameras=True, export_lights=True, export_colors=True)
with open(os.path.join(out, "settings.txt"), "w") as f:
    f.write("%d %d\n" % (scene.render.resolution_x, scene.render.resolution_y))
