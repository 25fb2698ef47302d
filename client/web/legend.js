// The legend of each view mode: the colour ramp the shaders use (shaders/colormap.glsl, shown in
// display sRGB), its range and unit from the session (GET /api/v1/sessions/{id}: "legends"), the
// tool view's colours from the materials' tag colours, the normals view's axes.

import { linearToHex } from "./params_panel.js";

const smooth = (a, b, t) => { const x = Math.max(0, Math.min(1, (t - a) / (b - a))); return x * x * (3 - 2 * x); };
const byte = (x) => Math.round(255 * Math.max(0, Math.min(1, x)));

// heightRamp and heatRamp of colormap.glsl before their square (the shader's move to linear
// light, which the display's sRGB curve about undoes).
export function heightRamp(t) {
  t = Math.max(0, Math.min(1, t));
  return [byte(smooth(0, 0.55, t)), byte(smooth(0.45, 1, t)), byte(smooth(0.8, 1, t) * 0.6)];
}
export function heatRamp(t) {
  t = Math.max(0, Math.min(1, t));
  const v = [1, t, t * t, t * t * t], v2 = [v[2] * v[2], v[3] * v[2]];
  const dot = (k, k2) => k[0] * v[0] + k[1] * v[1] + k[2] * v[2] + k[3] * v[3] + k2[0] * v2[0] + k2[1] * v2[1];
  return [
    byte(dot([0.13572138, 4.6153926, -42.66032258, 132.13108234], [-152.94239396, 59.28637943])),
    byte(dot([0.09140261, 2.19418839, 4.84296658, -14.18503333], [4.27729857, 2.82956604])),
    byte(dot([0.1066733, 12.64194608, -60.58204836, 110.36276771], [-89.90310912, 27.34824973])),
  ];
}

function gradient(ramp) {
  const stops = [];
  for (let i = 0; i <= 10; ++i) stops.push(`rgb(${ramp(i / 10).join(",")}) ${i * 10}%`);
  return `linear-gradient(to right, ${stops.join(", ")})`;
}

function rampLegend(root, title, ramp, [lo, hi], unit) {
  root.innerHTML = "";
  const t = document.createElement("div");
  t.textContent = title;
  const bar = document.createElement("div");
  bar.className = "ramp";
  bar.style.background = gradient(ramp);
  const ends = document.createElement("div");
  ends.className = "ends";
  ends.innerHTML = `<span>${lo.toFixed(2)} ${unit}</span><span>${hi.toFixed(2)} ${unit}</span>`;
  root.append(t, bar, ends);
}

// mode: the view mode; legends: the session's; materials: GET /params's list.
export function showLegend(root, mode, legends, materials) {
  root.hidden = false;
  root.dataset.mode = mode;
  if (mode === "height" && legends) {
    rampLegend(root, "height from the nominal surface", heightRamp, legends.height_um, "µm");
  } else if (mode === "roughness" && legends) {
    rampLegend(root, "local roughness Ra", heatRamp, legends.ra_um, "µm");
  } else if (mode === "normals") {
    root.innerHTML = "normal (x, y, z) ∈ [−1, 1] as (red, green, blue) ∈ [0, 1]";
  } else if (mode === "tool" && materials) {
    root.innerHTML = "";
    for (const m of materials) {
      const tag = (m.params || []).find((p) => p.name === "tag_color");
      if (!tag) continue;
      const row = document.createElement("div");
      row.innerHTML = `<span class="swatch" style="background:${linearToHex(tag.value)}"></span>`;
      row.append(m.name);
      root.appendChild(row);
    }
  } else {
    root.hidden = true;
  }
}
