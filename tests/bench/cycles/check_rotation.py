"""Which way Blender's Mapping node turns an equirectangular world (run inside Blender 3.4):

    blender -b --factory-startup -P check_rotation.py -- MARKED.exr [DEG ...]

Writes MARKED.exr, a map coloured by direction in our mapping (shaders/environment.glsl:
u = 0.5 - atan2(y, x) / 2 pi, v = acos(z) / pi, top row first): red around +x, green around +y,
blue around -y, grey around -x, a yellow cap at the zenith and a magenta one at the nadir. Then
renders the world alone (Cycles, a 10-degree camera at the origin) looking along +x, +y, -x, -y,
+z and -z with the Mapping node (Point) at each Z angle (default 0 and 90) and prints the colour
seen. The same MARKED.exr can be given to `dextwin simulate --environment`.
"""

import math
import sys

import bpy
import numpy as np
from mathutils import Vector

MARKS = {"red": (1, 0, 0), "green": (0, 1, 0), "blue": (0, 0, 1), "grey": (0.5, 0.5, 0.5),
         "yellow": (1, 1, 0), "magenta": (1, 0, 1)}
LOOKS = {"+x": (1, 0, 0), "+y": (0, 1, 0), "-x": (-1, 0, 0), "-y": (0, -1, 0), "+z": (0, 0, 1),
         "-z": (0, 0, -1)}


def marked_map(width=360, height=180):
    """(height, width, 4) RGBA, top row first."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    phi = np.degrees((0.5 - u) * 2 * math.pi)[None, :].repeat(height, 0)
    theta = np.degrees(v * math.pi)[:, None].repeat(width, 1)
    image = np.zeros((height, width, 4), np.float32)
    image[..., 3] = 1
    bands = [(np.abs(phi) < 45, "red"), ((phi >= 45) & (phi < 135), "green"),
             ((phi >= -135) & (phi < -45), "blue"), (np.abs(phi) >= 135, "grey"),
             (theta < 20, "yellow"), (theta > 160, "magenta")]
    for mask, name in bands:
        image[mask, :3] = MARKS[name]
    return image


def save_exr(image, path):
    img = bpy.data.images.new("marked", image.shape[1], image.shape[0], float_buffer=True)
    img.pixels.foreach_set(image[::-1].ravel())  # Blender's rows are bottom first
    img.filepath_raw = path
    img.file_format = "OPEN_EXR"
    img.save()


def set_world(path):
    world = bpy.data.worlds.new("marked")
    bpy.context.scene.world = world
    world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    mapping = nodes.new("ShaderNodeMapping")
    mapping.vector_type = "POINT"
    texture = nodes.new("ShaderNodeTexEnvironment")
    texture.image = bpy.data.images.load(path)
    links.new(nodes.new("ShaderNodeTexCoord").outputs["Generated"], mapping.inputs["Vector"])
    links.new(mapping.outputs["Vector"], texture.inputs["Vector"])
    links.new(texture.outputs["Color"], nodes["Background"].inputs["Color"])
    return mapping


def seen(scene, direction):
    """The name of the mark nearest the mean colour a camera along `direction` sees."""
    camera = scene.camera
    camera.rotation_euler = Vector((0, 0, -1)).rotation_difference(Vector(direction)).to_euler()
    scene.render.filepath = "/tmp/dextwin_check_rotation.exr"
    bpy.ops.render.render(write_still=True)
    pixels = np.array(bpy.data.images.load(scene.render.filepath).pixels[:]).reshape(-1, 4)
    colour = pixels[:, :3].mean(0)
    return min(MARKS, key=lambda m: np.sum((np.array(MARKS[m]) - colour) ** 2))


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if not argv:
        raise SystemExit("usage: blender -b --factory-startup -P check_rotation.py -- MARKED.exr [DEG ...]")
    path, angles = argv[0], [float(a) for a in argv[1:]] or [0.0, 90.0]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    save_exr(marked_map(), path)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.samples = 4
    scene.cycles.use_denoising = False
    scene.render.resolution_x = scene.render.resolution_y = 8
    scene.render.image_settings.file_format = "OPEN_EXR"
    data = bpy.data.cameras.new("camera")
    data.angle = math.radians(10)
    scene.camera = bpy.data.objects.new("camera", data)
    scene.collection.objects.link(scene.camera)
    mapping = set_world(path)
    for angle in angles:
        mapping.inputs["Rotation"].default_value = (0, 0, math.radians(angle))
        looks = ", ".join(f"{name} {seen(scene, d)}" for name, d in LOOKS.items())
        print(f"MAPPING Z {angle:+g} deg: looking along {looks}")


main()
