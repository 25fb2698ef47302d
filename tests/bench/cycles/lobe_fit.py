#!/usr/bin/python3
"""How well one read, or a few taps, of the prefiltered map stand for the whole GGX lobe
(shaders/environment_lobe.glsl), against a Monte Carlo integral of the lobe itself.

For 15 faces of the pocket seen from our iso camera (a milled floor, its walls, tilted faces;
roughness 0.15, 0.32, 0.55) it prints the display value (our tone curve, 0..255) of the true
lobe's reflection of an equirectangular map and the mean absolute error, in levels, of:
  one    the split sum's one read about the mirror direction, leaning to the normal (Lagarde)
  taps   reads at points of the visible normals' disc along the plane of incidence, each a
         prefiltered lobe `width` times as wide (alpha), weighted by G2 / G1(v), normalised,
         times the DFG term (as environment_lobe.glsl does)
The map's texels over 64 x its mean are clipped first: our renderer takes them out of the map as
disc lights. "Prefiltered" here is a Monte Carlo GGX lobe at n = v = r, as env_prefilter.comp
makes the map's levels. Run by hand, not in CI (a minute a map):

  /usr/bin/python3 lobe_fit.py [MAP.exr]   (default: Blender's interior.exr)
"""
import itertools
import sys

import numpy as np
import OpenImageIO as oiio

import dextwin_look as look

INTERIOR = "/usr/share/blender/datafiles/studiolights/world/interior.exr"
EYE = np.array([218.6925, -118.6925, 159.954])  # our iso camera on the pocket (compare.py's job)
F0 = np.array([0.56, 0.565, 0.578])
FACES = {"floor": ([50, 50, 40], [0, 0, 1]), "wall +x": ([100, 50, 25], [1, 0, 0]),
         "wall -y": ([50, 0, 25], [0, -1, 0]), "tilted": ([80, 20, 45], [0.5, -0.5, 0.707]),
         "wall -x": ([0, 50, 25], [-0.3, -0.95, 0.1])}
# (offsets along the disc's axis in the plane of incidence, width in alpha)
VARIANTS = {"taps 2 (main)": ((-0.35, 0.35), 1.0), "taps 3": ((-0.5, 0.0, 0.5), 0.75),
            "centre only": ((0.0,), 1.0)}


def load(path):
    env = oiio.ImageBuf(path).get_pixels(oiio.FLOAT)[..., :3]
    lum = env @ np.array([0.2126, 0.7152, 0.0722])
    cap = 64.0 * lum.mean()
    return np.where((lum > cap)[..., None], env * (cap / np.maximum(lum, 1e-9))[..., None], env)


class Lobes:
    def __init__(self, env, seed=1):
        self.env = env
        self.rng = np.random.default_rng(seed)

    def lookup(self, d):
        h, w, _ = self.env.shape
        u = 0.5 - np.arctan2(d[:, 1], d[:, 0]) / (2 * np.pi)
        v = np.arccos(np.clip(d[:, 2], -1, 1)) / np.pi
        return self.env[np.clip((v * h).astype(int), 0, h - 1), (u * w).astype(int) % w]

    def half_vectors(self, n, alpha, count):
        u1, u2 = self.rng.random(count), self.rng.random(count)
        ct = np.sqrt((1 - u1) / (1 + (alpha * alpha - 1) * u1))
        st, ph = np.sqrt(1 - ct * ct), 2 * np.pi * u2
        x, y = frame(n)
        return (st * np.cos(ph))[:, None] * x + (st * np.sin(ph))[:, None] * y + ct[:, None] * n, ct

    def truth(self, p, n, rough, count=400000):
        v = unit(EYE - p)
        a = rough * rough
        h, ct = self.half_vectors(n, a, count)
        vh = h @ v
        l = 2 * vh[:, None] * h - v
        nl, nv = l @ n, v @ n
        ok = (nl > 0) & (vh > 0)
        g = g1(np.maximum(nl, 1e-6), a) * g1(nv, a)
        f = F0 + (1 - F0) * ((1 - vh) ** 5)[:, None]
        w = f * (g * vh / (nv * ct))[:, None] * ok[:, None]
        return (w * self.lookup(l)).mean(0)

    def prefiltered(self, r, rough, count=60000):
        h, _ = self.half_vectors(r, rough * rough, count)
        l = 2 * (h @ r)[:, None] * h - r
        nl = np.maximum(l @ r, 0.0)
        return (self.lookup(l) * nl[:, None]).sum(0) / nl.sum()

    def dfg(self, nv, rough, count=200000):
        a = rough * rough
        n, v = np.array([0, 0, 1.0]), np.array([np.sqrt(1 - nv * nv), 0, nv])
        h, ct = self.half_vectors(n, a, count)
        vh = h @ v
        nl = (2 * vh[:, None] * h - v)[:, 2]
        ok = (nl > 0) & (vh > 0)
        w = g1(np.maximum(nl, 1e-6), a) * g1(nv, a) * vh / (nv * ct) * ok
        fc = (1 - vh) ** 5
        return (w * (1 - fc)).mean(), (w * fc).mean()

    def one_read(self, p, n, rough):
        v = unit(EYE - p)
        r = 2 * (v @ n) * n - v
        a = rough * rough
        s = 1 - a
        d = unit(n + (r - n) * (s * (np.sqrt(s) + a)))
        scale, bias = self.dfg(v @ n, rough)
        return self.prefiltered(d, rough) * (F0 * scale + bias)

    def taps(self, p, n, rough, offsets, width):
        v = unit(EYE - p)
        a = rough * rough
        nv = v @ n
        tv = unit(v - n * nv)
        vl = np.array([np.sqrt(1 - nv * nv), nv])
        vh = unit(np.array([a * vl[0], vl[1]]))
        t2 = np.array([-vh[1], vh[0]])
        s = 0.5 * (1 + vh[1])
        spread = min(vl[0] / 0.8660254, 1.0)
        lam = lambda w: 0.5 * (np.sqrt(1 + (a * w[0] / max(w[1], 1e-4)) ** 2) - 1)
        tap_rough = np.sqrt(1 + (width - 1) * spread) * rough
        total, weight = np.zeros(3), 0.0
        for y in offsets:
            p2 = (1 - s) + s * y * spread
            nh = p2 * t2 + np.sqrt(max(0.0, 1 - p2 * p2)) * vh
            h = unit(np.array([a * nh[0], max(nh[1], 1e-6)]))
            l = 2 * (vl @ h) * h - vl
            if l[1] <= 0:
                continue
            w = (1 + lam(vl)) / (1 + lam(vl) + lam(l))
            total += w * self.prefiltered(l[0] * tv + l[1] * n, tap_rough)
            weight += w
        scale, bias = self.dfg(nv, rough)
        return total / weight * (F0 * scale + bias)


def unit(x):
    return x / np.linalg.norm(x)


def frame(n):
    x = unit(np.cross([0.31, 0.17, 0.93] if abs(n[2]) < 0.9 else [1, 0, 0], n))
    return x, np.cross(n, x)


def g1(c, a):
    return 2 * c / (c + np.sqrt(a * a + (1 - a * a) * c * c))


def display(radiance):
    return 255.0 * look.display_color(np.asarray(radiance)[None, :], 1.0, "pbr-neutral")[0]


def main(argv):
    lobes = Lobes(load(argv[1] if len(argv) > 1 else INTERIOR))
    errors = {}
    for (name, (p, n)), rough in itertools.product(FACES.items(), (0.15, 0.32, 0.55)):
        p, n = np.array(p, float), unit(np.array(n, float))
        want = display(lobes.truth(p, n, rough))
        row = {"one": display(lobes.one_read(p, n, rough))}
        for label, (offsets, width) in VARIANTS.items():
            row[label] = display(lobes.taps(p, n, rough, offsets, width))
        cells = []
        for label, got in row.items():
            e = float(np.abs(got - want).mean())
            errors.setdefault(label, []).append(e)
            cells.append(f"{label} {e:4.1f}")
        print(f"{name:8} r {rough:.2f} N.V {unit(EYE - p) @ n:.2f} true {np.round(want)}: "
              + ", ".join(cells))
    for label, e in errors.items():
        print(f"{label:14} mean error {np.mean(e):5.2f} levels, largest {np.max(e):5.2f}")


if __name__ == "__main__":
    main(sys.argv)
