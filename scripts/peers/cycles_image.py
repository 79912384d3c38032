# Renders a Relief scene file made of built-in planes and spheres with diffuse materials, suns,
# point and rect lights and a constant sky (scenes/bench/flat.json, scenes/peers/lamps.json) with
# Blender Cycles on the CPU, to a linear float EXR, for an image comparison
# (scripts/peers/compare_image.sh):
#   blender -b --factory-startup -P scripts/peers/cycles_image.py -- SCENE.json OUT.exr SPP THREADS [SEED]
# The geometry is Relief's, vertex for vertex: the plane's and the sphere's vertices, triangles
# and smooth normals are computed here with the formulas of renderer/scene/shapes.cpp, so that
# the two images differ by how they are rendered, not by what is rendered. Pixel filter: a
# 1-pixel box in both (Relief renders with --filter box).
# Relief is +Y up, Blender +Z up: Relief (x, y, z) is Blender (x, -z, y).
import json
import math
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from relief_blender import add_camera, add_light, setup_cycles, to_blender  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
scene_path, out, spp, threads = args[0], args[1], int(args[2]), int(args[3])
seed = int(args[4]) if len(args) > 4 else 0
with open(scene_path) as f:
    spec = json.load(f)


def fail(where, message):
    sys.stderr.write("%s: %s: %s\n" % (scene_path, where, message))
    sys.exit(2)


def around(phi):  # shapes.cpp: (-sin phi, 0, -cos phi), phi = 0 at -Z
    return (-math.sin(phi), 0.0, -math.cos(phi))


def plane(size, resolution):
    """make_plane: a (resolution + 1)^2 grid in XZ facing +Y, quads split as add_grid_quads."""
    verts, normals = [], []
    for j in range(resolution + 1):
        for i in range(resolution + 1):
            u, v = i / resolution, j / resolution
            verts.append(((u - 0.5) * size, 0.0, -(0.5 - v) * size))
            normals.append((0.0, 1.0, 0.0))
    return verts, normals, grid_quads(0, resolution, resolution)


def grid_quads(first, columns, rows):
    stride = columns + 1
    tris = []
    for j in range(rows):
        for i in range(columns):
            a = first + j * stride + i
            b, c = a + 1, a + stride
            tris += [(a, c, b), (b, c, c + 1)]
    return tris


def sphere(radius, resolution):
    """make_uv_sphere: one pole vertex per segment, rings - 1 rows of segments + 1 vertices."""
    segments, rings = resolution, max(2, resolution // 2)
    verts, normals, tris = [], [], []
    for i in range(segments):
        verts.append((0.0, radius, 0.0))
        normals.append((0.0, 1.0, 0.0))
    body = len(verts)
    for j in range(1, rings):
        theta = math.pi * j / rings
        for i in range(segments + 1):
            a = around(2.0 * math.pi * i / segments)
            n = (a[0] * math.sin(theta), math.cos(theta), a[2] * math.sin(theta))
            verts.append(tuple(radius * c for c in n))
            normals.append(n)
    south = len(verts)
    for i in range(segments):
        verts.append((0.0, -radius, 0.0))
        normals.append((0.0, -1.0, 0.0))
    stride = segments + 1
    last_row = body + (rings - 2) * stride
    for i in range(segments):
        c = body + i
        tris.append((i, c, c + 1))
        a = last_row + i
        tris.append((a, south + i, a + 1))
    return verts, normals, tris + grid_quads(body, segments, rings - 2)


scene = setup_cycles(spec, out, spp, threads, seed)
scene.cycles.transparent_max_bounces = scene.cycles.max_bounces
scene.cycles.sample_clamp_direct = 0.0

materials = {}
for name, m in spec.get("materials", {}).items():
    bsdf = m.get("bsdf", {})
    if bsdf.get("type") != "diffuse" or m.get("detail"):
        fail("materials." + name, "only diffuse materials without detail are supported here")
    r = bsdf.get("reflectance", 0.5)
    r = r if isinstance(r, list) else [r, r, r]
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.remove(nodes["Principled BSDF"])
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (r[0], r[1], r[2], 1.0)
    links.new(diffuse.outputs["BSDF"], nodes["Material Output"].inputs["Surface"])
    materials[name] = mat

for k, o in enumerate(spec.get("objects", [])):
    where = "objects[%d]" % k
    shape = o.get("shape")
    if shape == "plane":
        verts, normals, tris = plane(o.get("size", 1.0), o.get("resolution", 1))
    elif shape == "sphere":
        verts, normals, tris = sphere(o.get("radius", 1.0), o.get("resolution", 32))
    else:
        fail(where, "only plane and sphere shapes are supported here, got %r" % shape)
    t = o.get("transform", {})
    if set(t) - {"translate"}:
        fail(where + ".transform", "only translate is supported here")
    d = t.get("translate", [0, 0, 0])
    mesh = bpy.data.meshes.new(shape)
    mesh.from_pydata([to_blender((p[0] + d[0], p[1] + d[1], p[2] + d[2])) for p in verts], [], tris)
    mesh.polygons.foreach_set("use_smooth", [True] * len(mesh.polygons))
    mesh.use_auto_smooth = True  # Blender 3.x: custom normals need it
    mesh.normals_split_custom_set_from_vertices([to_blender(n) for n in normals])
    mesh.materials.append(materials[o["material"]])
    obj = bpy.data.objects.new(shape, mesh)
    # No shadow-terminator offset (Cycles' default moves shadow ray origins of smooth-shaded
    # meshes 0.1 of the way to the smooth surface): Relief traces from the triangle.
    obj.cycles.shadow_terminator_geometry_offset = 0.0
    scene.collection.objects.link(obj)

add_camera(scene, spec["cameras"][0])
for k, light in enumerate(spec.get("lights", [])):
    error = add_light(scene, light)
    if error:
        fail("lights[%d]" % k, error)

start = time.time()
bpy.ops.render.render(write_still=True)
print("CYCLES_IMAGE seconds=%.3f" % (time.time() - start))
