"""Renders one dextwin mesh in Cycles, as compare.py's job file asks (run inside Blender 3.4):

    blender -b --factory-startup -P cycles_render.py -- JOB.json

JOB.json (compare.py writes it): the PLY, the materials of stock and cut faces, the environment
map with its rotation and strength (the only light), the samples, and one camera and EXR path
per render. Writes each EXR (linear RGBA, premultiplied, film transparent) and JOB's "timings" JSON
(seconds per render). Needs numpy in Blender's Python (Debian: python3-numpy).
"""

import json
import math
import sys
import time

import bpy
import numpy as np
from mathutils import Matrix, Vector

PLY_TYPES = {"float": "<f4", "uint": "<u4", "uchar": "u1", "int": "<i4"}


def read_ply(path):
    """Positions, normals (or None), triangle indices and per-face tags of dextwin's binary PLY
    (sim/surface/src/mesh_export.cpp writePly: float x y z [nx ny nz], then per face a uchar 3,
    three uint indices and a uint tag)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"end_header\n")
    if not data.startswith(b"ply\n") or end < 0:
        raise ValueError(f"{path}: not a PLY file")
    header = data[:end].decode("ascii").splitlines()
    if "format binary_little_endian 1.0" not in header:
        raise ValueError(f"{path}: not binary little-endian PLY")
    counts, vertex_props = {}, []
    element = None
    for line in header:
        words = line.split()
        if words[:1] == ["element"]:
            element = words[1]
            counts[element] = int(words[2])
        elif words[:1] == ["property"] and element == "vertex":
            vertex_props.append((words[2], PLY_TYPES[words[1]]))
    face_dtype = np.dtype([("n", "u1"), ("i", "<u4", 3), ("tag", "<u4")])
    vertices = np.frombuffer(data, np.dtype(vertex_props), counts["vertex"], end + 11)
    faces = np.frombuffer(data, face_dtype, counts["face"], end + 11 + vertices.nbytes)
    if np.any(faces["n"] != 3):
        raise ValueError(f"{path}: a face that is not a triangle")
    positions = np.stack([vertices[a] for a in "xyz"], -1)
    names = vertices.dtype.names
    normals = np.stack([vertices[a] for a in ("nx", "ny", "nz")], -1) if "nx" in names else None
    return positions, normals, faces["i"], faces["tag"]


def principled_metal(name, spec):
    """Principled BSDF, metallic 1: base colour = our F0, roughness = our perceptual roughness
    (Cycles and our GGX both take alpha = roughness^2), single-scatter GGX as ours."""
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    bsdf = material.node_tree.nodes["Principled BSDF"]
    bsdf.distribution = "GGX"
    bsdf.inputs["Base Color"].default_value = (*spec["f0"], 1.0)
    bsdf.inputs["Metallic"].default_value = 1.0
    bsdf.inputs["Roughness"].default_value = spec["roughness"]
    return material


def add_part(job):
    positions, normals, triangles, tags = read_ply(job["ply"])
    mesh = bpy.data.meshes.new("part")
    mesh.vertices.add(len(positions))
    mesh.vertices.foreach_set("co", positions.astype(np.float32).ravel())
    mesh.loops.add(3 * len(triangles))
    mesh.loops.foreach_set("vertex_index", triangles.astype(np.int32).ravel())
    mesh.polygons.add(len(triangles))
    mesh.polygons.foreach_set("loop_start", np.arange(0, 3 * len(triangles), 3, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(len(triangles), 3, np.int32))
    mesh.polygons.foreach_set("use_smooth", np.ones(len(triangles), bool))
    # Material 0 the stock's faces, 1 the cuts' (tags from first_cut_tag on).
    is_cut = (tags >= job["first_cut_tag"]).astype(np.int32)
    mesh.polygons.foreach_set("material_index", is_cut)
    mesh.materials.append(principled_metal("stock", job["materials"]["stock"]))
    mesh.materials.append(principled_metal("cut", job["materials"]["cut"]))
    mesh.update()
    if normals is not None:  # the file's normals, split at sharp edges as our renderer's
        mesh.use_auto_smooth = True
        mesh.normals_split_custom_set_from_vertices(normals.astype(np.float32))
    part = bpy.data.objects.new("part", mesh)
    bpy.context.scene.collection.objects.link(part)
    return len(triangles), int(is_cut.sum())


def set_world(env):
    """Equirectangular map, rotated about +z by the Mapping node (Point), as the world."""
    world = bpy.data.worlds.new("environment")
    bpy.context.scene.world = world
    world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    coords = nodes.new("ShaderNodeTexCoord")
    mapping = nodes.new("ShaderNodeMapping")
    mapping.vector_type = "POINT"
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(env["mapping_z_deg"]))
    texture = nodes.new("ShaderNodeTexEnvironment")
    texture.image = bpy.data.images.load(env["file"], check_existing=True)
    texture.projection = "EQUIRECTANGULAR"
    texture.interpolation = "Linear"
    background = nodes["Background"]
    background.inputs["Strength"].default_value = env["strength"]
    links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
    links.new(mapping.outputs["Vector"], texture.inputs["Vector"])
    links.new(texture.outputs["Color"], background.inputs["Color"])


def set_camera(scene, camera):
    """Our Camera (eye, target, up, vertical field of view) as a Blender camera, which looks
    along its local -z with +y up."""
    eye, target, up = (Vector(camera[k]) for k in ("eye_mm", "target_mm", "up"))
    forward = (target - eye).normalized()
    right = forward.cross(up).normalized()
    true_up = right.cross(forward)
    rotation = Matrix((right, true_up, -forward)).transposed().to_4x4()
    data = bpy.data.cameras.new("camera")
    data.sensor_fit = "VERTICAL"
    data.sensor_height = 24.0
    data.lens = 0.5 * data.sensor_height / math.tan(0.5 * camera["vertical_fov_rad"])
    data.clip_start, data.clip_end = camera["near_mm"], camera["far_mm"]
    obj = bpy.data.objects.new("camera", data)
    obj.matrix_world = Matrix.Translation(eye) @ rotation
    scene.collection.objects.link(obj)
    scene.camera = obj
    scene.render.resolution_x, scene.render.resolution_y = camera["width_px"], camera["height_px"]
    scene.render.resolution_percentage = 100


def set_cycles(scene, samples, seed):
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.use_denoising = False
    scene.cycles.seed = seed
    # A box filter one pixel wide, as our multisample resolve.
    scene.cycles.pixel_filter_type = "BOX"
    scene.cycles.filter_width = 1.0
    scene.render.film_transparent = True
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_mode = "RGBA"
    scene.render.image_settings.color_depth = "32"


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 1:
        raise SystemExit("usage: blender -b --factory-startup -P cycles_render.py -- JOB.json")
    with open(argv[0]) as f:
        job = json.load(f)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    t0 = time.perf_counter()
    triangles, cut_triangles = add_part(job)
    set_world(job["environment"])
    set_cycles(scene, job["samples"], job.get("seed", 0))
    timings = {"load_s": time.perf_counter() - t0, "triangles": triangles,
               "cut_triangles": cut_triangles, "renders": []}
    for render in job["renders"]:
        set_camera(scene, render["camera"])
        scene.render.filepath = render["exr"]
        t = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        timings["renders"].append({"exr": render["exr"], "render_s": time.perf_counter() - t})
    with open(job["timings"], "w") as f:
        json.dump(timings, f, indent=1)


main()
