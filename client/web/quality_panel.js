// QualityPanel: what the part and the stream are doing — the live rates (frames a second, samples
// a second, the latency each frame's header carries, render and encode time, versions) and the
// session's figures (removed volume, and per analysed surface Ra, Rz, Rt, Sa and the chatter
// frequency).

function rows(table, entries) {
  table.textContent = "";
  for (const [name, value, key] of entries) {
    const tr = table.insertRow();
    tr.insertCell().textContent = name;
    const td = tr.insertCell();
    td.textContent = value;
    if (key) td.dataset.key = key;
  }
}

const fixed = (v, digits) => (typeof v === "number" && isFinite(v) ? v.toFixed(digits) : "–");

export class QualityPanel {
  constructor(liveTable, figuresTable) {
    this.liveTable = liveTable;
    this.figuresTable = figuresTable;
    this.reset();
  }

  reset() {
    this.frames = [];      // arrival times of the last frames (ms), for fps
    this.header = null;
    this.latencyUs = 0;
    this.samples = [];     // [time ms, trajectory_samples] of the last seconds, for samples/s
    this.info = null;
    this.state = "connecting";
  }

  frame(h) {
    const now = performance.now();
    // The header's latency is the newest batch's, arrival to encoded frame: it measures the
    // first frame of each model version (later ones are the same version seen again).
    if (!this.header || h.version !== this.header.version) this.latencyUs = h.latency_us;
    this.header = h;
    this.frames.push(now);
    while (this.frames.length > 2 && now - this.frames[0] > 3000) this.frames.shift();
  }

  fps() {
    const f = this.frames;
    if (f.length < 2) return 0;
    const span = performance.now() - f[0];
    return span > 0 ? (f.length - 1) * 1000 / span : 0;
  }

  sessionInfo(info) {
    const now = performance.now();
    this.info = info;
    this.samples.push([now, info.trajectory_samples]);
    while (this.samples.length > 2 && now - this.samples[0][0] > 5000) this.samples.shift();
  }

  samplesPerSecond() {
    const s = this.samples;
    if (s.length < 2) return 0;
    const [t0, n0] = s[0], [t1, n1] = s[s.length - 1];
    return t1 > t0 ? (n1 - n0) * 1000 / (t1 - t0) : 0;
  }

  // Seconds since the sample count last changed (null: unknown).
  idleSeconds() {
    const s = this.samples;
    if (s.length < 2) return null;
    const last = s[s.length - 1][1];
    let i = s.length - 1;
    while (i > 0 && s[i - 1][1] === last) --i;
    return (s[s.length - 1][0] - s[i][0]) / 1000;
  }

  render() {
    const h = this.header, info = this.info;
    rows(this.liveTable, [
      ["state", this.state, "state"],
      ["frames / s", fixed(this.fps(), 1), "fps"],
      ["samples / s", fixed(this.samplesPerSecond(), 0), "samples_per_s"],
      ["sample → frame latency", this.latencyUs ? `${fixed(this.latencyUs / 1000, 0)} ms` : "–", "latency_ms"],
      ["render / encode", h ? `${fixed(h.render_us / 1000, 1)} / ${fixed(h.encode_us / 1000, 1)} ms` : "–", "render_ms"],
      ["frame", h ? `${h.width}×${h.height} q${h.quality} · version ${h.version}` : "–", "frame"],
      ["model version", info ? String(info.version) : "–", "version"],
      ["batches / samples", info ? `${info.last_sequence} / ${info.trajectory_samples}` : "–", "samples"],
      ["viewers", info ? String(info.viewers) : "–", "viewers"],
    ]);
  }

  figures(f) {
    const entries = [
      ["removed volume", `${fixed(f.removed_volume_mm3, 2)} mm³`, "removed_volume_mm3"],
      ["final volume", `${fixed(f.final_volume_mm3, 2)} mm³`, "final_volume_mm3"],
      ["trajectory samples", String(f.trajectory_samples ?? "–"), "trajectory_samples"],
    ];
    for (const r of f.roughness || []) {
      const name = `${r.process_kind} ${r.patch}`;
      entries.push([`${name}: Ra / Rz / Rt`,
        `${fixed(r.Ra_um, 3)} / ${fixed(r.Rz_um, 3)} / ${fixed(r.Rt_um, 3)} µm`, `roughness.${r.patch}.R`]);
      entries.push([`${name}: Sa`, r.Sa_um === undefined ? "–" : `${fixed(r.Sa_um, 3)} µm`,
        `roughness.${r.patch}.Sa`]);
      entries.push([`${name}: chatter`, r.chatter_frequency_hz === undefined ? "none found"
        : `${fixed(r.chatter_frequency_hz, 1)} Hz, ${fixed(r.chatter_amplitude_um, 3)} µm`,
        `roughness.${r.patch}.chatter`]);
    }
    rows(this.figuresTable, entries);
  }
}
