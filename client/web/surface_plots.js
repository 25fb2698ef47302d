// SurfacePlots: the paper's figures of an analysed surface, drawn with uPlot — every axial
// profile overlaid with one chosen angle highlighted (its Fig. 9), and the height map (its
// Fig. 12: uPlot's axes and scales, the cells painted in its draw hook) — from
// GET /api/v1/sessions/{id}/surfaces[/N].

import { api, sessionPath } from "./api.js";
import { heightRamp } from "./legend.js";

const uPlot = window.uPlot;

export class SurfacePlots {
  constructor({ note, surfaceSelect, angleSelect, profileBox, heightBox }) {
    Object.assign(this, { note, surfaceSelect, angleSelect, profileBox, heightBox });
    this.session = null;
    this.data = null;
    this.profilePlot = null;
    this.heightPlot = null;
    surfaceSelect.addEventListener("change", () => this.load(Number(surfaceSelect.value)));
    angleSelect.addEventListener("change", () => this.drawProfiles());
  }

  async open(session) {
    this.session = session;
    this.clear();
    let list;
    try {
      list = await api(sessionPath(session, "/surfaces"));
    } catch (e) {
      this.note.textContent = e.message;
      return;
    }
    const surfaces = list.surfaces || [];
    this.surfaceSelect.textContent = "";
    for (const s of surfaces) {
      const o = document.createElement("option");
      o.value = s.index;
      o.textContent = `${s.kind} ${s.name} (${s.profiles} profiles, Ra ${s.ra_um.toFixed(3)} µm)`;
      this.surfaceSelect.appendChild(o);
    }
    this.note.textContent = surfaces.length ? "" : "no analysed surface in this session";
    if (surfaces.length) await this.load(surfaces[0].index);
  }

  clear() {
    this.profilePlot?.destroy();
    this.heightPlot?.destroy();
    this.profilePlot = this.heightPlot = null;
    this.data = null;
    this.profileBox.dataset.series = "0";
  }

  async load(index) {
    const width = Math.max(300, this.profileBox.clientWidth || 400);
    try {
      this.data = await api(sessionPath(this.session, `/surfaces/${index}?max_points=${2 * width}&max_cells=${width * 160}`));
    } catch (e) {
      this.note.textContent = e.message;
      return;
    }
    const series = this.data.profiles.series;
    this.angleSelect.textContent = "";
    series.forEach((s, i) => {
      const o = document.createElement("option");
      o.value = i;
      o.textContent = `${s.label} · ${(s.angle_rad * 180 / Math.PI).toFixed(1)}°`;
      this.angleSelect.appendChild(o);
    });
    this.drawProfiles();
    this.drawHeights();
  }

  drawProfiles() {
    this.profilePlot?.destroy();
    this.profilePlot = null;
    const d = this.data;
    if (!d) return;
    const series = d.profiles.series;
    const chosen = Number(this.angleSelect.value || 0);
    this.profileBox.dataset.series = String(series.length);
    if (!series.length || !d.profiles.u_mm) return;
    const data = [d.profiles.u_mm, ...series.map((s) => s.heights_um)];
    const lines = series.map((s, i) => ({
      label: s.label,
      stroke: i === chosen ? "#d62728" : "rgba(31, 119, 180, 0.25)",
      width: i === chosen ? 2 : 1,
      points: { show: false },
    }));
    // The highlighted profile drawn last, over the others.
    const order = [...series.keys()].filter((i) => i !== chosen).concat([chosen]);
    const opts = {
      title: `axial profiles (${series.length}), ${series[chosen].label} highlighted`,
      width: Math.max(300, this.profileBox.clientWidth || 400), height: 240,
      legend: { show: false },
      scales: { x: { time: false } },
      axes: [{ label: "axial position (mm)" }, { label: "height (µm)" }],
      series: [{ label: "u (mm)" }, ...order.map((i) => lines[i])],
    };
    this.profilePlot = new uPlot(opts, [data[0], ...order.map((i) => data[i + 1])], this.profileBox);
  }

  drawHeights() {
    this.heightPlot?.destroy();
    this.heightPlot = null;
    const h = this.data?.heights;
    if (!h || !h.rows || !h.cols) return;
    const lo = h.min_um, hi = h.max_um;
    // An image of the cells, painted under uPlot's axes in its draw hook.
    const image = new ImageData(h.cols, h.rows);
    for (let r = 0; r < h.rows; ++r) {
      for (let c = 0; c < h.cols; ++c) {
        const t = hi > lo ? (h.values_um[r * h.cols + c] - lo) / (hi - lo) : 0.5;
        const [R, G, B] = heightRamp(t);
        const k = 4 * ((h.rows - 1 - r) * h.cols + c);  // rows rise upwards
        image.data[k] = R; image.data[k + 1] = G; image.data[k + 2] = B; image.data[k + 3] = 255;
      }
    }
    const bitmap = createImageBitmap(image);
    const vLabel = h.v_unit === "rad" ? "angle (rad)" : "along the stroke (mm)";
    const opts = {
      title: `height map, ${lo.toFixed(2)} … ${hi.toFixed(2)} µm (black → yellow)`,
      width: Math.max(300, this.heightBox.clientWidth || 400), height: 260,
      legend: { show: false },
      scales: { x: { time: false, range: [h.u0_mm, h.u1_mm] }, y: { range: [h.v0, h.v1] } },
      axes: [{ label: "axial position (mm)" }, { label: vLabel }],
      series: [{}, { stroke: "transparent", points: { show: false } }],
      hooks: {
        draw: [async (u) => {
          const b = await bitmap;
          const { left, top, width, height } = u.bbox;
          u.ctx.save();
          u.ctx.imageSmoothingEnabled = false;
          u.ctx.drawImage(b, left, top, width, height);
          u.ctx.restore();
        }],
      },
    };
    this.heightPlot = new uPlot(opts, [[h.u0_mm, h.u1_mm], [h.v0, h.v1]], this.heightBox);
  }
}
