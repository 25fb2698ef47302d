"""What our renderer does, written again in Python so that Cycles can be given the same scene.

Every function here copies a piece of the C++/GLSL code named in its docstring; when that code
changes, change the copy here in the same commit. numpy only (runs in system python3 and in
Blender's).
"""

import math

import numpy as np

# --- camera: render/src/camera.cpp ---------------------------------------------------------------

# kPresets of camera.cpp: the direction from the target to the eye, and the up vector.
VIEW_PRESETS = {
    "iso": ((1.0, -1.0, 0.8), (0.0, 0.0, 1.0)),
    "front": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    "back": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "left": ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "right": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "top": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    "bottom": ((0.0, 0.0, -1.0), (0.0, -1.0, 0.0)),
}
CAMERA_VERTICAL_FOV_RAD = 0.6  # Camera::vertical_fov_rad
FRAME_MARGIN = 0.08  # frameBox's default margin


def frame_box(lo, hi, view, width_px, height_px, zoom=1.0):
    """render::zoomed(render::frameBox(box, preset, w, h), zoom) as a dict of plain lists.

    The eye looks at the box centre from the preset's direction, far enough that the bounding
    sphere fits the narrower field of view with 8 % to spare; zoom narrows the field of view,
    the eye staying where it is."""
    if view not in VIEW_PRESETS:
        raise ValueError(f"view {view!r} is not one of {', '.join(VIEW_PRESETS)}")
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    direction, up = (np.asarray(v, float) for v in VIEW_PRESETS[view])
    target = 0.5 * (lo + hi)
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 1e-3)
    aspect = width_px / height_px
    half_v = 0.5 * CAMERA_VERTICAL_FOV_RAD
    half_h = math.atan(math.tan(half_v) * aspect)
    distance = radius * (1.0 + FRAME_MARGIN) / math.sin(min(half_v, half_h))
    eye = target + direction / np.linalg.norm(direction) * distance
    fov = CAMERA_VERTICAL_FOV_RAD
    if zoom > 0:
        fov = 2.0 * math.atan(math.tan(0.5 * fov) / zoom)
    return {
        "eye_mm": eye.tolist(),
        "target_mm": target.tolist(),
        "up": up.tolist(),
        "vertical_fov_rad": fov,
        "near_mm": max(distance - radius * 1.5, distance * 1e-3),
        "far_mm": distance + radius * 1.5,
        "width_px": width_px,
        "height_px": height_px,
    }


BACKGROUND_SRGB = (0.16, 0.17, 0.19)  # FrameSettings::background_srgb (frame_settings.h)


# --- materials: render/src/material.cpp ----------------------------------------------------------

# kMetals of material.cpp: linear RGB F0 by `--metal` name (steel by default).
METAL_F0 = {"steel": (0.562, 0.565, 0.578), "aluminium": (0.913, 0.922, 0.924),
            "titanium": (0.542, 0.497, 0.449), "brass": (0.910, 0.778, 0.423),
            "carbide": (0.45, 0.45, 0.46)}
FIRST_CUT_TAG = 16  # sim/kernel/stock.h kFirstCutTag: tags below it are the stock's faces

# cutMaterial(): the pbr view's GGX roughness (perceptual, alpha = r^2) per process kind.
CUT_ROUGHNESS = {"turned": 0.2, "ground": 0.22, "broached": 0.28, "milled": 0.32}
# cutMaterial(): the gradient noise on the cut faces (shaders/noise.glsl's fbmNoiseFiltered with
# lacunarity 2, gain 0.5): normal slope amplitude and octaves; turned faces have none (their
# micro-topography is the height patch).
CUT_NOISE = {"turned": (0.0, 0), "ground": (0.25, 3), "broached": (0.2, 2), "milled": (0.08, 2)}
# shaders/noise.glsl kNoiseGradientVariance: one gradient component's variance of one octave.
NOISE_GRADIENT_VARIANCE = 0.4962


def noise_folded_roughness(kind):
    """The perceptual roughness our pbr view gives a cut face of `kind` where its noise is finer
    than a pixel (shaders/surface_shading.glsl): every octave's slope variance s2 (per axis, the
    amplitude squared times the octave's gradient variance) adds 2 s2 to alpha^2."""
    amplitude, octaves = CUT_NOISE[kind]
    # Octave i: amplitude 0.5^i, frequency 2^i, so each has the first one's slope scale.
    s2 = amplitude * amplitude * octaves * NOISE_GRADIENT_VARIANCE
    return (CUT_ROUGHNESS[kind] ** 4 + 2.0 * s2) ** 0.25


# The scene JSON's process keys (proto/dextwin/v1/scene.proto) and the material each makes.
PROCESS_KIND = {"turning": "turned", "grinding": "ground", "broaching": "broached"}


def metal_f0(metal):
    if metal not in METAL_F0:
        raise ValueError(f"metal {metal!r} is not one of {', '.join(METAL_F0)}")
    return METAL_F0[metal]


def stock_material(metal):
    """stockMaterial(metal): F0 = 0.8 x the metal's, roughness 0.55."""
    return {"name": "stock", "f0": [0.8 * c for c in metal_f0(metal)], "roughness": 0.55}


def cut_material(scene, scene_path, metal):
    """The cut material of a scene: cutMaterial() of its processes' kind (milled where a process
    is none of turning, grinding, broaching). Neither the PLY nor the report carries the cut
    records (which process made a tag), so a scene mixing kinds is refused."""
    kinds = set()
    for process in scene.get("processes", []):
        kinds.add(next((PROCESS_KIND[k] for k in PROCESS_KIND if k in process), "milled"))
    if len(kinds) > 1:
        raise ValueError(f"{scene_path}: processes of several kinds ({', '.join(sorted(kinds))}); "
                         "the mesh's tags do not say which cut which face")
    kind = kinds.pop() if kinds else "milled"
    return {"name": kind, "f0": list(metal_f0(metal)), "roughness": CUT_ROUGHNESS[kind]}


# --- procedural studio: render/src/scene_resources.cpp productStudio(), shaders/env_studio.comp --

def product_studio():
    """SceneResourcesOptions::productStudio(): the studio our CLI lights its frames with when no
    map is given. Soft boxes: (azimuth, elevation, width, height deg, radiance)."""
    return {
        "width_px": 256, "zenith": 0.75, "horizon": 0.22, "floor": (0.45, 0.45, 0.46),
        "horizon_blend_deg": 3.0, "edge_softness": 0.15,
        "softboxes": [(35.0, 40.0, 50.0, 30.0, 9.0), (-60.0, 65.0, 18.0, 70.0, 5.0),
                      (-140.0, 15.0, 70.0, 22.0, 3.0), (-90.0, -25.0, 60.0, 25.0, 4.0),
                      (20.0, -35.0, 40.0, 20.0, 2.5)],
    }


def equirect_direction(u, v):
    """environmentDirection() of shaders/environment.glsl: phi = (0.5 - u) 2 pi, theta = v pi,
    z up; u = 0.5 looks along +x, v = 0 (the image's top row) is the zenith."""
    phi, theta = (0.5 - u) * 2.0 * math.pi, v * math.pi
    return np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1)


def _smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def studio_radiance(d, studio):
    """studioRadiance() of env_studio.comp for unit directions d (..., 3)."""
    z = d[..., 2]
    elevation = np.arcsin(np.clip(z, -1.0, 1.0))
    backdrop = studio["horizon"] + (studio["zenith"] - studio["horizon"]) * np.sqrt(np.maximum(z, 0))
    blend = math.radians(studio["horizon_blend_deg"])
    above = _smoothstep(-blend, blend, elevation)[..., None]
    radiance = np.asarray(studio["floor"]) * (1 - above) + backdrop[..., None] * above
    edge = studio["edge_softness"]
    for az_deg, el_deg, w_deg, h_deg, box_radiance in studio["softboxes"]:
        az, el = math.radians(az_deg), math.radians(el_deg)
        centre = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        right = np.array([-math.sin(az), math.cos(az), 0.0])
        up = np.cross(right, centre)
        half_tan = np.array([math.tan(math.radians(w_deg) / 2), math.tan(math.radians(h_deg) / 2)])
        c = d @ centre
        safe_c = np.where(c > 0, c, 1.0)
        q = np.stack([d @ right, d @ up], -1) / (safe_c[..., None] * half_tan)
        inside = 1.0 - _smoothstep(1.0 - edge, 1.0, np.abs(q))
        w = np.where(c > 0, inside[..., 0] * inside[..., 1], 0.0)[..., None]
        diffuser = (1.0 - 0.125 * np.sum(q * q, -1))[..., None]
        radiance = radiance * (1 - w) + box_radiance * diffuser * w
    return radiance


def studio_map(studio):
    """The equirectangular image Environment::studio() makes (main() of env_studio.comp: 2 x 2
    samples per texel), (height, width, 3) float32, top row first (the zenith)."""
    width = studio["width_px"]
    height = width // 2
    total = np.zeros((height, width, 3))
    for j in range(2):
        for i in range(2):
            u = (np.arange(width) + 0.25 + 0.5 * i) / width
            v = (np.arange(height) + 0.25 + 0.5 * j) / height
            uu, vv = np.meshgrid(u, v)
            total += studio_radiance(equirect_direction(uu, vv), studio)
    return (total / 4.0).astype(np.float32)


# --- tone mapping: shaders/tonemap.glsl ----------------------------------------------------------

def linear_to_srgb(c):
    """linearToSrgb() of tonemap.glsl (clamped to [0, 1] first)."""
    c = np.clip(c, 0.0, 1.0)
    return np.where(c < 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


def aces_narkowicz(x):
    """filmic() of tonemap.glsl before the switch: Narkowicz's 2015 fit of ACES."""
    return np.clip((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)


def pbr_neutral(color):
    """Khronos PBR Neutral (github.com/KhronosGroup/ToneMapping, PBR_Neutral):
    startCompression 0.8 - 0.04, desaturation 0.15. color (..., 3), linear."""
    start, desaturation = 0.8 - 0.04, 0.15
    x = np.min(color, -1, keepdims=True)
    offset = np.where(x < 0.08, x - 6.25 * x * x, 0.04)
    color = color - offset
    peak = np.max(color, -1, keepdims=True)
    d = 1.0 - start
    new_peak = 1.0 - d * d / (peak + d - start)
    safe_peak = np.where(peak > 0, peak, 1.0)
    g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0)
    compressed = color * (new_peak / safe_peak)
    compressed = compressed * (1 - g) + new_peak * g
    return np.where(peak < start, color, compressed)


TONE_CURVES = {"aces-narkowicz": aces_narkowicz, "pbr-neutral": pbr_neutral}


def display_color(radiance, exposure, tone):
    """displayColor() of shaders/tonemap.glsl: linear radiance -> display value in [0, 1]
    (exposure, then the tone curve, then sRGB). `tone` names the curve tonemap.glsl uses: keep
    it equal to the shader's (compare.py --tone)."""
    return linear_to_srgb(TONE_CURVES[tone](radiance * exposure))
