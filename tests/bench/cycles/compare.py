#!/usr/bin/python3
"""Our frames against Cycles: the standard scenes drawn by `dextwin simulate --image` and by
Blender's Cycles from the same mesh, camera, materials and environment, compared over the
part's pixels (PSNR, mean absolute difference, silhouette IoU). A benchmark run by hand, not in
CI; README.md says what it measures and how to rerun it.

Needs system python3 with numpy and OpenImageIO (Debian: python3-numpy python3-openimageio) and
Blender 3.4 with numpy in its Python (Debian's blender uses the system's).
"""

import argparse
import json
import math
import pathlib
import subprocess
import sys
import time

import numpy as np
import OpenImageIO as oiio

import dextwin_look as look

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[2]
BLENDER_WORLDS = pathlib.Path("/usr/share/blender/datafiles/studiolights/world")
ENVIRONMENT_NAMES = ("city", "courtyard", "forest", "interior", "night", "studio", "sunrise",
                     "sunset")
# The Mapping node's Z angle (vector type Point) for our --environment-rotation R: both read the
# map at Rz(R) d for a world direction d (shaders/environment.glsl; README.md, "Rotation").
CYCLES_ROTATION_SIGN = 1.0
# Our CLI's --tone-curve values (and the report's render.tone_curve) -> --tone, and back.
REPORT_TONE = {"pbr-neutral": "pbr-neutral", "aces": "aces-narkowicz",
               "khronos-pbr-neutral": "pbr-neutral"}
CLI_TONE = {"pbr-neutral": "pbr-neutral", "aces-narkowicz": "aces"}


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--dextwin", type=pathlib.Path, default=REPO / "build/release/client/dextwin",
                   help="our CLI")
    p.add_argument("--blender", default="blender", help="Blender 3.4")
    p.add_argument("--scenes", nargs="+", default=["turning", "pocket"],
                   help="scene files, or names of server/scenes/NAME.json")
    p.add_argument("--views", nargs="+", default=["iso", "iso:3"],
                   help="VIEW[:ZOOM], VIEW one of " + ", ".join(look.VIEW_PRESETS))
    p.add_argument("--looks", nargs="+", default=["pbr", "metal"], choices=["pbr", "metal"])
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=360)
    p.add_argument("--samples", type=int, default=256, help="Cycles samples per pixel")
    p.add_argument("--seed", type=int, default=0,
                   help="Cycles' seed (two seeds measure the reference's own noise)")
    p.add_argument("--lod", type=float, default=0.05,
                   help="mesh simplification, mm (both renderers draw this mesh)")
    p.add_argument("--environment", default="interior",
                   help="NAME (" + " ".join(ENVIRONMENT_NAMES) + "), an equirectangular FILE, "
                   "or procedural (our built-in studio, rebuilt for Cycles)")
    p.add_argument("--environment-rotation", type=float, default=0.0,
                   help="degrees about world +z")
    p.add_argument("--environment-strength", type=float, default=1.0)
    p.add_argument("--exposure", type=float, default=1.0)
    p.add_argument("--metal", default="steel", choices=sorted(look.METAL_F0))
    p.add_argument("--tone", choices=sorted(look.TONE_CURVES), default="pbr-neutral",
                   help="the tone curve of shaders/tonemap.glsl, passed to our CLI as "
                   "--tone-curve where it has it")
    p.add_argument("--shaders", type=pathlib.Path,
                   help="our shader directory, passed to dextwin (default: the CLI's own)")
    p.add_argument("--out", type=pathlib.Path, default=REPO / "build/cycles",
                   help="output directory")
    p.add_argument("--live", action="store_true",
                   help="our frames as the live ones are drawn: 1 sample, deferred, with ambient "
                   "occlusion (else 4 samples, forward, none)")
    p.add_argument("--ao-radius", type=float, default=None,
                   help="our ambient occlusion radius, mm (with --live; default: the CLI's)")
    p.add_argument("--topography", action="store_true",
                   help="give Cycles our micro-topography: the cylindrical height patch "
                   "(turned faces) as exact normals, and the cut faces' sub-pixel noise folded "
                   "into their roughness as our pbr view folds it (its EXRs and panels then end "
                   "in -topo)")
    p.add_argument("--reuse", action="store_true",
                   help="keep meshes, frames and EXRs already in --out (recompare only)")
    return p.parse_args(argv)


def parse_view(spec):
    """'iso:3' -> ('iso', 3.0, 'iso-z3'): preset, zoom, and the name its files carry."""
    name, _, zoom = spec.partition(":")
    if name not in look.VIEW_PRESETS:
        raise SystemExit(f"--views {spec}: {name!r} is not one of {', '.join(look.VIEW_PRESETS)}")
    try:
        factor = float(zoom) if zoom else 1.0
    except ValueError:
        raise SystemExit(f"--views {spec}: zoom {zoom!r} is not a number")
    return name, factor, name if factor == 1.0 else f"{name}-z{zoom}"


def scene_path(name):
    path = pathlib.Path(name)
    if not path.suffix:
        path = REPO / "server/scenes" / f"{name}.json"
    if not path.is_file():
        raise SystemExit(f"--scenes {name}: no scene file {path}")
    return path


def run(cmd, log):
    """Runs cmd at lower priority, its output appended to log; fails naming the command."""
    with open(log, "a") as f:
        f.write("$ " + " ".join(map(str, cmd)) + "\n")
        f.flush()
        done = subprocess.run(["nice", "-n", "10", *map(str, cmd)], stdout=f, stderr=f)
    if done.returncode != 0:
        raise SystemExit(f"{cmd[0]} exited with {done.returncode}; see {log}")


def cli_options(dextwin):
    """The options of `dextwin simulate` this script may pass, as far as its --help lists them."""
    text = subprocess.run([str(dextwin), "simulate", "--help"], capture_output=True,
                          text=True).stdout
    wanted = ("--environment", "--environment-rotation", "--environment-strength", "--exposure",
              "--metal", "--tone-curve", "--contact-shadow", "--ao-radius")
    return {o for o in wanted if o + " " in text}


def environment_label(args):
    """The folder of a run's files under --out: 'interior', 'procedural', 'map-r90', ..."""
    label = pathlib.Path(args.environment).stem
    if args.environment_rotation:
        label += f"-r{args.environment_rotation:g}"
    if args.environment_strength != 1.0:
        label += f"-s{args.environment_strength:g}"
    return label


def environment_file(args, out):
    """The equirectangular map Cycles gets: a named Blender world, a file, or our studio."""
    if args.environment == "procedural":
        path = out / "procedural-studio.exr"
        write_image(path, look.studio_map(look.product_studio()))
        return path
    if args.environment in ENVIRONMENT_NAMES:
        path = BLENDER_WORLDS / f"{args.environment}.exr"
    else:
        path = pathlib.Path(args.environment)
    if not path.is_file():
        raise SystemExit(f"--environment {args.environment}: no such file {path}")
    return path.resolve()


def our_options(args, supported):
    """What our CLI is told of the look beyond the frame (only the options it has)."""
    values = {"--environment": args.environment,
              "--environment-rotation": args.environment_rotation,
              "--environment-strength": args.environment_strength,
              "--exposure": args.exposure, "--metal": args.metal,
              "--tone-curve": CLI_TONE[args.tone],
              # Cycles draws no ground: no shadow beside the part to count in its silhouette.
              "--contact-shadow": 0, "--ao-radius": args.ao_radius}
    out = []
    for option, value in values.items():
        if option in supported and value is not None:
            out += [option, str(value)]
    if args.live:
        out += ["--samples", "1", "--shading", "deferred"]
    return out


def render_ours(args, scene, view, look_name, paths, options, log):
    """One frame of ours; returns its report's render section. The first also writes the PLY."""
    name, zoom, _ = view
    if not (args.reuse and paths["png"].is_file() and paths["report"].is_file()):
        cmd = [args.dextwin, "simulate", scene, "--report", paths["report"], "--lod", args.lod,
               "--cluster-chunks", 0, "--image", paths["png"], "--width", args.width,
               "--height", args.height, "--mode", look_name, "--view", name, "--zoom", zoom,
               *options]
        if args.shaders:
            cmd += ["--shaders", args.shaders]
        if "ply" in paths:
            cmd += ["--mesh", paths["ply"]]
        run(cmd, log)
    return json.loads(paths["report"].read_text())["render"]


def write_patch_normals(path, patch):
    """The patch's exact surface normals per texel, object space, encoded n * 0.5 + 0.5: what
    Cycles samples through a Normal Map node, so that its 256 samples a pixel average the true
    slopes of grooves finer than the pixel (a Bump node takes its slope over the pixel's
    footprint and would smooth them away). Slopes by central differences (rows periodic), as
    the heights (um) over the columns' spacing and the rows' arc at the nominal radius (mm)."""
    height = read_image(path)[..., 0].astype(np.float64) * 1e-3  # mm
    rows, cols = height.shape
    du = (patch["u1_mm"] - patch["u0_mm"]) / max(cols - 1, 1)
    dv = 2.0 * np.pi * patch["radius_mm"] / rows
    s_u = np.gradient(height, du, axis=1)
    s_v = (np.roll(height, -1, axis=0) - np.roll(height, 1, axis=0)) / (2.0 * dv)
    axis, angle0 = np.array(patch["axis"]), np.array(patch["angle0"])
    side = np.cross(axis, angle0)
    theta = (np.arange(rows) * 2.0 * np.pi / rows)[:, None, None]
    radial = np.cos(theta) * angle0 + np.sin(theta) * side
    tangential = -np.sin(theta) * angle0 + np.cos(theta) * side
    n = radial - s_u[..., None] * axis - s_v[..., None] * tangential
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    out = path.with_name(path.stem + "-normals.exr")
    write_image(out, (n * 0.5 + 0.5).astype(np.float32))
    return out


def cylindrical_patch(args, scene, out, log):
    """Our CLI's height patch of the scene (`--patches`), as cycles_render.py's bump map takes
    it; None where the scene has no cylindrical patch or more than one."""
    folder = out / "patches"
    if not (args.reuse and folder.is_dir()):
        run([args.dextwin, "simulate", scene, "--patches", folder], log)
    found = []
    for path in sorted(folder.glob("*.exr")):
        if path.stem.endswith("-normals"):
            continue
        spec = oiio.ImageInput.open(str(path)).spec()
        if spec.get_string_attribute("dextwin:kind") != "cylindrical":
            continue
        patch = {"file": str(path.resolve()), "cols": spec.width, "rows": spec.height,
                 "axis": list(spec.getattribute("dextwin:axis")),
                 "axis_point_mm": list(spec.getattribute("dextwin:axis_point_mm")),
                 "angle0": list(spec.getattribute("dextwin:profile_x")),
                 "radius_mm": spec.getattribute("dextwin:nominal_radius_mm"),
                 "u0_mm": spec.getattribute("dextwin:u0_mm"),
                 "u1_mm": spec.getattribute("dextwin:u1_mm")}
        patch["normals"] = str(write_patch_normals(path, patch).resolve())
        found.append(patch)
    if len(found) != 1:
        with open(log, "a") as f:
            f.write(f"--topography: {len(found)} cylindrical patches in {folder}; "
                    "Cycles draws the mesh smooth\n")
        return None
    return found[0]


def ply_bounds(path):
    """The box of a binary PLY's vertices."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    start = next(i for i, l in enumerate(header) if l.startswith("element vertex"))
    count = int(header[start].split()[2])
    props = 0
    for line in header[start + 1:]:
        if not line.startswith("property"):
            break
        props += 1
    xyz = np.frombuffer(data, "<f4", count * props, end + 11).reshape(count, props)[:, :3]
    return xyz.min(0).astype(float), xyz.max(0).astype(float)


def frame_camera(render, lo, hi, view, args, log):
    """The camera of our frame: the report's where it gives one (near and far planes as
    frameBox sets them), else frameBox replicated from the PLY's box; logs how far apart the
    two are."""
    camera = look.frame_box(lo, hi, view[0], args.width, args.height, view[1])
    reported = render.get("camera")
    if not reported:
        return camera, "frameBox from the PLY"
    from_report = dict(camera, eye_mm=reported["eye_mm"], target_mm=reported["target_mm"],
                       up=reported["up"],
                       vertical_fov_rad=math.radians(reported["vertical_fov_deg"]))
    eye_mm = float(np.linalg.norm(np.subtract(camera["eye_mm"], reported["eye_mm"])))
    fov = camera["vertical_fov_rad"] / from_report["vertical_fov_rad"] - 1.0
    with open(log, "a") as f:
        f.write(f"camera {view[2]}: frameBox of the PLY's box is {eye_mm:.4f} mm from the "
                f"report's eye, field of view {fov:+.2e} relative\n")
    return from_report, "the report"


def render_cycles(args, job_path, job, log):
    """Runs Blender on the job; returns seconds per render (None each where reused, unknown)."""
    timings = pathlib.Path(job["timings"])
    if not (args.reuse and all(pathlib.Path(r["exr"]).is_file() for r in job["renders"])):
        job_path.write_text(json.dumps(job, indent=1))
        run([args.blender, "-b", "--factory-startup", "-P", HERE / "cycles_render.py", "--",
             job_path], log)
    try:
        return [r["render_s"] for r in json.loads(timings.read_text())["renders"]]
    except (OSError, KeyError, ValueError):
        return [None] * len(job["renders"])


def read_image(path):
    """(height, width, channels) float32; 8-bit files scaled to 0..255."""
    image = oiio.ImageBuf(str(path))
    if image.has_error:
        raise SystemExit(f"{path}: {image.geterror()}")
    pixels = image.get_pixels(oiio.FLOAT)
    if image.spec().format == oiio.UINT8:
        pixels = pixels * 255.0
    return pixels


def write_image(path, pixels):
    """float (h, w, c): EXR as it is, PNG as 0..255 rounded."""
    path.parent.mkdir(parents=True, exist_ok=True)
    png = path.suffix == ".png"
    if png:
        pixels = np.clip(np.rint(pixels), 0, 255).astype(np.uint8)
    out = oiio.ImageOutput.create(str(path))
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2],
                          oiio.UINT8 if png else oiio.FLOAT)
    if not out or not out.open(str(path), spec) or not out.write_image(pixels):
        raise SystemExit(f"{path}: {oiio.geterror()}")
    out.close()


def background_of():
    """Our frame's background colour, FrameSettings::background_srgb in 8 bits (a close-up may
    cover every corner, so it is not read from the frame)."""
    return np.rint(255.0 * np.asarray(look.BACKGROUND_SRGB))


def cycles_display(exr, background, exposure, tone):
    """Cycles' premultiplied linear RGBA through our tone curve, over our background (mixed in
    display values, as our multisample resolve mixes them), 0..255, and its alpha."""
    alpha = exr[..., 3:4]
    radiance = exr[..., :3] / np.maximum(alpha, 1e-6)
    part = 255.0 * look.display_color(radiance, exposure, tone)
    return np.rint(alpha * part + (1.0 - alpha) * background), alpha[..., 0]


def compare(ours, cycles, alpha, background):
    """PSNR (dB, peak 255) and mean absolute difference (of 255) over the pixels Cycles covers
    (alpha > 0.5); the IoU of that silhouette with our pixels that are not background."""
    cycles_mask = alpha > 0.5
    ours_mask = np.any(np.abs(ours - background) > 1.5, -1)
    diff = (ours - cycles)[cycles_mask]
    mse = float(np.mean(diff ** 2))
    union = np.count_nonzero(cycles_mask | ours_mask)
    return {
        "psnr_db": 10.0 * math.log10(255.0 ** 2 / mse) if mse > 0 else math.inf,
        "mad": float(np.mean(np.abs(diff))),
        "iou": np.count_nonzero(cycles_mask & ours_mask) / union if union else 1.0,
    }, ours_mask, cycles_mask


def write_panels(stem, ours, cycles, ours_mask, cycles_mask):
    """STEM.png: ours | cycles | |difference| x 4; STEM-silhouette.png: both white, ours only
    red, Cycles only cyan."""
    diff = np.clip(4.0 * np.abs(ours - cycles), 0, 255)
    write_image(stem.with_suffix(".png"), np.concatenate([ours, cycles, diff], 1))
    silhouette = np.zeros(ours.shape)
    silhouette[ours_mask] += (255, 0, 0)
    silhouette[cycles_mask] += (0, 255, 255)
    write_image(stem.parent / (stem.name + "-silhouette.png"), np.clip(silhouette, 0, 255))


def check_tone(args, render):
    """Warns where our report names another tone curve than --tone."""
    reported = render.get("tone_curve")
    if reported and REPORT_TONE.get(reported) != args.tone:
        print(f"warning: --tone {args.tone}, but our report says {reported}", file=sys.stderr)


def bench_scene(args, scene_file, views, env_file, options, out, log):
    """Our frames and Cycles' of one scene; one result row per (view, look)."""
    out = out / scene_file.stem
    out.mkdir(parents=True, exist_ok=True)
    ply = out / "mesh.ply"
    renders = {}
    for view in views:
        for look_name in args.looks:
            live = "-live" if args.live else ""  # the same Cycles frames, ours drawn live
            paths = {"png": out / f"ours-{view[2]}-{look_name}{live}.png",
                     "report": out / f"ours-{view[2]}-{look_name}{live}.json"}
            if not renders and not (args.reuse and ply.is_file()):
                paths["ply"] = ply  # the first frame writes the mesh
            renders[view[2], look_name] = render_ours(args, scene_file, view, look_name, paths,
                                                      options, log)
    lo, hi = ply_bounds(ply)
    cameras = [frame_camera(renders[v[2], args.looks[0]], lo, hi, v, args, log) for v in views]
    scene = json.loads(scene_file.read_text())
    cut = look.cut_material(scene, scene_file, args.metal)
    topo = ""
    if args.topography:
        patch = cylindrical_patch(args, scene_file, out, log)
        if patch:
            cut["patch"] = patch
        # The cut faces' noise, finer than a pixel in these frames, folded into the roughness as
        # our pbr view folds it.
        cut["roughness"] = look.noise_folded_roughness(cut["name"])
        topo = "-topo"
    job = {
        "ply": str(ply), "first_cut_tag": look.FIRST_CUT_TAG,
        "materials": {"stock": look.stock_material(args.metal), "cut": cut},
        "environment": {"file": str(env_file), "strength": args.environment_strength,
                        "mapping_z_deg": CYCLES_ROTATION_SIGN * args.environment_rotation},
        "samples": args.samples, "seed": args.seed, "timings": str(out / f"cycles-timings{topo}.json"),
        "renders": [{"camera": c, "exr": str(out / f"cycles-{v[2]}{topo}.exr")}
                    for v, (c, _) in zip(views, cameras)],
    }
    cycles_s = render_cycles(args, out / f"cycles-job{topo}.json", job, log)
    rows = []
    for view, seconds, (_, camera_from) in zip(views, cycles_s, cameras):
        exr = read_image(out / f"cycles-{view[2]}{topo}.exr")
        for look_name in args.looks:
            render = renders[view[2], look_name]
            live = "-live" if args.live else ""
            png = out / f"ours-{view[2]}-{look_name}{live}.png"
            ours = read_image(png)[..., :3]
            background = background_of()
            check_tone(args, render)
            cycles, alpha = cycles_display(exr, background, render.get("exposure", args.exposure),
                                           args.tone)
            metrics, ours_mask, cycles_mask = compare(ours, cycles, alpha, background)
            write_panels(out / f"compare-{view[2]}-{look_name}{live}{topo}", ours, cycles, ours_mask,
                         cycles_mask)
            rows.append({"scene": scene_file.stem, "view": view[2], "look": look_name,
                         **metrics, "cycles_s": seconds,
                         "ours_ms": render["timings_ms"]["render"], "camera": camera_from,
                         "our_environment": render.get("environment", "procedural (implicit)")})
    return rows


def table(rows):
    head = "| scene | view | look | PSNR dB | MAD /255 | IoU | Cycles s | ours ms |"
    lines = [head, "|" + "---|" * 8]
    for r in rows:
        cycles = f"{r['cycles_s']:.1f}" if r["cycles_s"] is not None else "-"
        lines.append(f"| {r['scene']} | {r['view']} | {r['look']} | {r['psnr_db']:.2f} | "
                     f"{r['mad']:.2f} | {r['iou']:.4f} | {cycles} | {r['ours_ms']:.0f} |")
    return "\n".join(lines)


def main(argv):
    args = parse_args(argv)
    if not args.dextwin.is_file():
        raise SystemExit(f"--dextwin {args.dextwin}: no such file (build it, or name one)")
    views = [parse_view(v) for v in args.views]
    scenes = [scene_path(s) for s in args.scenes]
    out = args.out / environment_label(args)
    out.mkdir(parents=True, exist_ok=True)
    log = out / "log.txt"
    supported = cli_options(args.dextwin)
    like_for_like = "--environment" in supported or args.environment == "procedural"
    if not like_for_like:
        print(f"warning: {args.dextwin} has no --environment: our frames use the procedural "
              f"studio, Cycles {args.environment}: not like for like", file=sys.stderr)
    env_file = environment_file(args, out)
    options = our_options(args, supported)
    start = time.perf_counter()
    rows = []
    for scene in scenes:
        rows += bench_scene(args, scene, views, env_file, options, out, log)
    result = {"environment": args.environment, "rotation_deg": args.environment_rotation,
              "strength": args.environment_strength, "tone": args.tone,
              "dextwin": str(args.dextwin), "samples": args.samples,
              "like_for_like": like_for_like, "rows": rows}
    (out / "results.json").write_text(json.dumps(result, indent=1))
    (out / "results.md").write_text(table(rows) + "\n")
    print(table(rows))
    print(f"({time.perf_counter() - start:.0f} s; images and log in {out})")


if __name__ == "__main__":
    main(sys.argv[1:])
