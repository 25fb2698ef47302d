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


def add_height_patch(material, patch):
    """Our cylindrical height patch (compare.py --topography) as a normal map on the material,
    mapped as shaders/height_field.glsl maps it: column (u - u0) / (u1 - u0) * (cols - 1) with
    u = dot(p, axis); row angle / (2 pi) * rows, the angle right-handed about the axis from
    angle0; rows periodic. The detail fades out where |dot(n, axis)| goes from
    0.7 to 0.95 (end faces), as ours does."""
    nodes, links = material.node_tree.nodes, material.node_tree.links
    bsdf = nodes["Principled BSDF"]

    def node(op, a, b=None):
        n = nodes.new("ShaderNodeMath")
        n.operation = op
        for i, v in enumerate((a, b)):
            if v is None:
                continue
            if isinstance(v, (int, float)):
                n.inputs[i].default_value = v
            else:
                links.new(v, n.inputs[i])
        return n.outputs[0]

    def dot(vector_socket, direction):
        n = nodes.new("ShaderNodeVectorMath")
        n.operation = "DOT_PRODUCT"
        links.new(vector_socket, n.inputs[0])
        n.inputs[1].default_value = direction
        return n.outputs["Value"]

    axis = np.array(patch["axis"], float)
    angle0 = np.array(patch["angle0"], float)
    side = np.cross(axis, angle0)
    position = nodes.new("ShaderNodeTexCoord").outputs["Object"]  # the part sits at the origin
    rel = nodes.new("ShaderNodeVectorMath")
    rel.operation = "SUBTRACT"
    links.new(position, rel.inputs[0])
    rel.inputs[1].default_value = patch["axis_point_mm"]
    u_mm = dot(position, axis)
    angle = node("ARCTAN2", dot(rel.outputs[0], side), dot(rel.outputs[0], angle0))
    turns = node("FRACT", node("DIVIDE", angle, 2.0 * math.pi))
    cols, rows = patch["cols"], patch["rows"]
    col = node("MULTIPLY", node("DIVIDE", node("SUBTRACT", u_mm, patch["u0_mm"]),
                                patch["u1_mm"] - patch["u0_mm"]), cols - 1)
    s = node("DIVIDE", node("ADD", col, 0.5), cols)
    # Blender's v runs up from the image's last row; the patch's row 0 is its first.
    t = node("SUBTRACT", 1.0, node("DIVIDE", node("ADD", node("MULTIPLY", turns, rows), 0.5), rows))
    uv = nodes.new("ShaderNodeCombineXYZ")
    links.new(s, uv.inputs[0])
    links.new(t, uv.inputs[1])
    # The patch's exact normals (compare.py's write_patch_normals), object space: each of a
    # pixel's samples takes the slope where it lands, so sub-pixel grooves average as they do on
    # the real surface.
    texture = nodes.new("ShaderNodeTexImage")
    texture.image = bpy.data.images.load(patch["normals"])
    texture.image.colorspace_settings.name = "Non-Color"
    texture.interpolation = "Linear"
    texture.extension = "REPEAT"
    links.new(uv.outputs[0], texture.inputs["Vector"])
    facing = node("ABSOLUTE", dot(nodes.new("ShaderNodeNewGeometry").outputs["Normal"], axis))
    fade = nodes.new("ShaderNodeMapRange")
    fade.interpolation_type = "SMOOTHSTEP"
    links.new(facing, fade.inputs["Value"])
    fade.inputs["From Min"].default_value = 0.7
    fade.inputs["From Max"].default_value = 0.95
    fade.inputs["To Min"].default_value = 1.0
    fade.inputs["To Max"].default_value = 0.0
    normal_map = nodes.new("ShaderNodeNormalMap")
    normal_map.space = "OBJECT"
    links.new(fade.outputs["Result"], normal_map.inputs["Strength"])
    links.new(texture.outputs["Color"], normal_map.inputs["Color"])
    links.new(normal_map.outputs["Normal"], bsdf.inputs["Normal"])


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
    cut = principled_metal("cut", job["materials"]["cut"])
    if job["materials"]["cut"].get("patch"):
        add_height_patch(cut, job["materials"]["cut"]["patch"])
    mesh.materials.append(cut)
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
