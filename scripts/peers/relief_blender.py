# Shared by the Blender scripts in scripts/peers: a Relief scene file's camera, suns and constant
# environments in a Blender scene (Cycles). Relief is +Y up, Blender +Z up: Relief (x, y, z) is
# Blender (x, -z, y).
import math

import bpy
from mathutils import Vector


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


def add_light(scene, light):
    """A sun (irradiance, angular diameter in degrees, colour) or a constant environment
    (radiance, colour). Returns False for any other light."""
    color = light.get("color", [1.0, 1.0, 1.0])
    if light["type"] == "sun":
        sun_data = bpy.data.lights.new("sun", "SUN")
        sun_data.energy = light["irradiance"]
        sun_data.angle = math.radians(light.get("angular_diameter", 0.0))
        sun_data.color = color
        sun = bpy.data.objects.new("sun", sun_data)
        scene.collection.objects.link(sun)
        sun.rotation_euler = to_blender(light["direction"]).to_track_quat("-Z", "Y").to_euler()
        return True
    if light["type"] == "environment" and "file" not in light:
        world = bpy.data.worlds.new("world")
        world.use_nodes = True
        background = world.node_tree.nodes["Background"]
        background.inputs["Color"].default_value = (color[0], color[1], color[2], 1.0)
        background.inputs["Strength"].default_value = light["radiance"]
        scene.world = world
        return True
    return False
