# Shared by the Blender scripts in scripts/peers: a Relief scene file's camera and lights (suns,
# point and rect lights, constant environments) in a Blender scene (Cycles). Relief is +Y up, Blender +Z up: Relief (x, y, z) is
# Blender (x, -z, y).
import math
import os
import sys

import bpy
from mathutils import Matrix, Vector


def scene_file_path(scene_path, path):
    """A file named in a Relief scene file as Relief reads it: "$RELIEF_DATA/" is the shared
    data folder (the RELIEF_DATA variable, else ../shared/data beside the repository), and a
    relative path is relative to the scene file (docs/scene-format.md)."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    data = os.environ.get("RELIEF_DATA") or os.path.join(os.path.dirname(root), "shared", "data")
    return os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(scene_path)),
                                         path.replace("$RELIEF_DATA", data)))


def import_gltf(path):
    """Blender's glTF importer on PATH. Debian 12's Blender 3.4 importer uses numpy.bool, an
    alias that Debian's numpy 1.24 no longer has (the importer means the builtin)."""
    import numpy

    if not hasattr(numpy, "bool"):
        numpy.bool = bool
    bpy.ops.import_scene.gltf(filepath=path)


def setup_cycles(spec, out, spp, threads, seed, feature_set="SUPPORTED"):
    """An empty Blender scene rendered by Cycles on the CPU under Relief's sampling contract:
    SPP samples and SEED, no adaptive sampling and no denoising, the scene file's resolution
    (spec["render"], Relief's defaults where it has none) and path depth (Relief's max_depth N counts scattering events, Cycles'
    max_bounces counts bounces after the first hit: N - 1; with N in both, Cycles' image was up
    to 6 % brighter where light arrives after many bounces, scripts/peers/compare_image.sh), no
    clamping, a 1-pixel box pixel filter (Relief renders with --filter box; against Relief's
    Gaussian no width of Cycles' Blackman-Harris matched: relMSE 0.0012-0.0026), THREADS threads, the
    Standard view transform and a linear 32-bit EXR at OUT. Returns the scene."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.feature_set = feature_set
    scene.cycles.samples = spp
    scene.cycles.seed = seed
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.use_denoising = False
    render = spec.get("render", {})
    bounces = render.get("max_depth", 8) - 1
    scene.cycles.max_bounces = bounces
    scene.cycles.diffuse_bounces = bounces
    scene.cycles.glossy_bounces = bounces
    scene.cycles.sample_clamp_indirect = 0.0
    scene.cycles.pixel_filter_type = "BOX"
    scene.cycles.filter_width = 1.0
    scene.render.threads_mode = "FIXED"
    scene.render.threads = threads
    scene.render.resolution_x = render.get("width", 640)
    scene.render.resolution_y = render.get("height", 480)
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.view_settings.view_transform = "Standard"
    scene.render.filepath = out
    return scene


def to_blender(v):
    return Vector((v[0], -v[2], v[1]))


def add_camera(scene, cam):
    """A scene-file camera (position, look_at, vertical fov in degrees) as the active camera."""
    camera_data = bpy.data.cameras.new("camera")
    camera_data.sensor_fit = "VERTICAL"
    camera_data.angle = math.radians(cam["fov"])
    camera = bpy.data.objects.new("camera", camera_data)
    scene.collection.objects.link(camera)
    camera.location = to_blender(cam["position"])
    look = to_blender(cam["look_at"]) - camera.location
    camera.rotation_euler = look.to_track_quat("-Z", "Y").to_euler()
    scene.camera = camera


def add_lights(scene, spec, scene_path):
    """Every light of the Relief scene file SPEC (read from SCENE_PATH) through add_light;
    exits naming the scene file and the light's index at the first one it cannot add."""
    for k, light in enumerate(spec["lights"]):
        error = add_light(scene, light)
        if error:
            sys.exit("%s: lights[%d]: %s" % (scene_path, k, error))


def add_light(scene, light):
    """A sun (irradiance, angular diameter in degrees, colour), a point light (intensity), a
    one-sided rect light with perpendicular edges (radiance) or a constant environment
    (radiance, colour). Returns an error message for any other light, None when it was added.

    Blender gives point and area lights a power P in watts. Cycles' point light of power P has
    radiant intensity P / (4 pi) W/sr, so Relief's intensity I is P = 4 pi I. Its area light of
    power P and area A has radiance P / (4 A) W/(m^2 sr), not the P / (pi A) of a Lambertian
    emitter radiating P: Cycles scales area lights by 1/4 per unit area, as point lights by
    1 / (4 pi). So Relief's radiance L is P = 4 A L. Both were measured with
    scripts/peers/compare_image.sh on one light at a time of scenes/peers/lamps.json: with
    P = 4 pi I the point light's image means agree to 4 digits; with P = pi A L the rect light's
    image came out pi / 4 as bright in Cycles (0.0174 against 0.0222 in red)."""
    color = light.get("color", [1.0, 1.0, 1.0])
    if light["type"] == "point":
        if light.get("range", 0.0) > 0.0:
            return "a point light with a range is not supported here"
        point_data = bpy.data.lights.new("point", "POINT")
        point_data.energy = 4.0 * math.pi * light.get("intensity", 1.0)
        point_data.shadow_soft_size = 0.0  # a point, not a sphere
        point_data.color = color
        point = bpy.data.objects.new("point", point_data)
        scene.collection.objects.link(point)
        point.location = to_blender(light["position"])
        return None
    if light["type"] == "rect":
        u = to_blender(light.get("u", [1.0, 0.0, 0.0]))
        v = to_blender(light.get("v", [0.0, 0.0, 1.0]))
        if light.get("two_sided", False):
            return "two-sided rect lights are not supported here (Blender's are one-sided)"
        if abs(u.dot(v)) > 1e-6 * u.length * v.length:
            return "rect lights with edges u, v not perpendicular are not supported here"
        area_data = bpy.data.lights.new("rect", "AREA")
        area_data.shape = "RECTANGLE"
        area_data.size = u.length
        area_data.size_y = v.length
        area_data.energy = 4.0 * u.length * v.length * light.get("radiance", 1.0)
        area_data.color = color
        rect = bpy.data.objects.new("rect", area_data)
        scene.collection.objects.link(rect)
        # A Blender area light emits along its local -Z. Relief's emits along cross(u, v):
        # local X along u and Y along -v make -Z = -(u x -v) = u x v.
        x, y = u.normalized(), -v.normalized()
        rect.matrix_world = Matrix((
            (x[0], y[0], x.cross(y)[0], 0.0),
            (x[1], y[1], x.cross(y)[1], 0.0),
            (x[2], y[2], x.cross(y)[2], 0.0),
            (0.0, 0.0, 0.0, 1.0)))
        rect.location = to_blender(light["position"])
        return None
    if light["type"] == "sun":
        sun_data = bpy.data.lights.new("sun", "SUN")
        sun_data.energy = light["irradiance"]
        sun_data.angle = math.radians(light.get("angular_diameter", 0.0))
        sun_data.color = color
        sun = bpy.data.objects.new("sun", sun_data)
        scene.collection.objects.link(sun)
        sun.rotation_euler = to_blender(light["direction"]).to_track_quat("-Z", "Y").to_euler()
        return None
    if light["type"] == "environment" and "file" not in light:
        world = bpy.data.worlds.new("world")
        world.use_nodes = True
        background = world.node_tree.nodes["Background"]
        background.inputs["Color"].default_value = (color[0], color[1], color[2], 1.0)
        background.inputs["Strength"].default_value = light["radiance"]
        scene.world = world
        return None
    return "only suns, point lights, rect lights and constant environments are supported here"
