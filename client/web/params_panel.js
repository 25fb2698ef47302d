// ParamsPanel: the paper's automatic parameter UI — a control per shader parameter of every
// material the session's surfaces have, built from GET /params (name, type, range, label, value):
// sliders for ranges, colour pickers for colours, three fields for vectors. A change is PUT at
// once (coalesced to one request per kPutMs); the list is read again every kRefreshMs, and the
// controls are rebuilt when it changed (a shader reloaded with other parameters, a new tool cut).

import { api, sessionPath } from "./api.js";

const kPutMs = 100;
const kRefreshMs = 3000;

// Colours are linear RGB on the wire; a colour picker shows sRGB.
const toSrgb = (c) => (c <= 0.0031308 ? 12.92 * c : 1.055 * Math.pow(c, 1 / 2.4) - 0.055);
const toLinear = (c) => (c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4));
export function linearToHex(rgb) {
  return "#" + rgb.map((c) => Math.round(Math.max(0, Math.min(1, toSrgb(c))) * 255)
    .toString(16).padStart(2, "0")).join("");
}
export function hexToLinear(hex) {
  return [1, 3, 5].map((i) => Number(toLinear(parseInt(hex.slice(i, i + 2), 16) / 255).toFixed(5)));
}

function shape(list) {
  return JSON.stringify({
    revision: list.shader_revision ?? null,
    materials: (list.materials || []).map((m) => [m.name,
      (m.params || []).map((p) => [p.name, p.type, p.min, p.max, p.label])]),
  });
}

export class ParamsPanel {
  constructor(root, note) {
    this.root = root;
    this.note = note;
    this.session = null;
    this.list = null;
    this.shape = "";
    this.controls = new Map();  // "material/param" -> {set(value), busy()}
    this.pending = {};          // material -> {param: value}
    this.putTimer = null;
    this.timer = setInterval(() => this.refresh(), kRefreshMs);
  }

  open(session) {
    this.session = session;
    this.list = null;
    this.shape = "";
    this.root.textContent = "";
    this.controls.clear();
    this.refresh();
  }

  async refresh() {
    if (!this.session) return;
    let list;
    try {
      list = await api(sessionPath(this.session, "/params"));
    } catch (e) {
      this.note.textContent = e.message;
      return;
    }
    this.list = list;  // the tool view's legend reads the tag colours
    const s = shape(list);
    if (s !== this.shape) {
      this.shape = s;
      this.build(list);
    } else {
      for (const m of list.materials || []) {
        for (const p of m.params || []) this.controls.get(`${m.name}/${p.name}`)?.set(p.value);
      }
    }
    this.note.textContent = `${(list.materials || []).length} materials · changes apply to every viewer`;
  }

  build(list) {
    this.root.textContent = "";
    this.controls.clear();
    for (const m of list.materials || []) {
      const box = document.createElement("details");
      box.className = "material";
      box.dataset.material = m.name;
      box.open = (list.materials || []).length <= 3;
      const title = document.createElement("summary");
      title.textContent = m.name;
      box.appendChild(title);
      for (const p of m.params || []) box.appendChild(this.control(m.name, p));
      this.root.appendChild(box);
    }
  }

  control(material, p) {
    const row = document.createElement("div");
    row.className = "param";
    row.dataset.param = p.name;
    const label = document.createElement("label");
    label.textContent = p.label || p.name;
    label.title = `${p.name} (${p.type}${p.type === "color" ? "" : `, ${p.min} … ${p.max}`})`;
    row.appendChild(label);
    const shown = document.createElement("span");
    let busy = false;
    let set;
    const change = (value) => this.put(material, p.name, value, row);
    if (p.type === "color") {
      const input = document.createElement("input");
      input.type = "color";
      input.addEventListener("input", () => change(hexToLinear(input.value)));
      set = (v) => { if (!busy) { input.value = linearToHex(v); shown.textContent = input.value; } };
      input.addEventListener("focus", () => { busy = true; });
      input.addEventListener("blur", () => { busy = false; });
      row.appendChild(input);
    } else if (p.type === "vec3") {
      const box = document.createElement("span");
      box.className = "vec3";
      const inputs = [0, 1, 2].map(() => {
        const i = document.createElement("input");
        i.type = "number"; i.min = p.min; i.max = p.max; i.step = "any";
        i.addEventListener("change", () => change(inputs.map((x) => Number(x.value))));
        i.addEventListener("focus", () => { busy = true; });
        i.addEventListener("blur", () => { busy = false; });
        box.appendChild(i);
        return i;
      });
      set = (v) => { if (!busy) v.forEach((x, k) => { inputs[k].value = x; }); };
      row.appendChild(box);
    } else {
      const input = document.createElement("input");
      input.type = "range";
      input.min = p.min; input.max = p.max;
      input.step = p.type === "int" ? 1 : (p.max - p.min) / 1000;
      input.addEventListener("input", () => {
        shown.textContent = Number(input.value).toPrecision(3);
        change(p.type === "int" ? Math.round(Number(input.value)) : Number(input.value));
      });
      input.addEventListener("pointerdown", () => { busy = true; });
      input.addEventListener("pointerup", () => { busy = false; });
      set = (v) => { if (!busy) { input.value = v; shown.textContent = Number(v).toPrecision(3); } };
      row.appendChild(input);
    }
    row.appendChild(shown);
    set(p.value);
    this.controls.set(`${material}/${p.name}`, { set });
    return row;
  }

  put(material, name, value, row) {
    (this.pending[material] ||= {})[name] = value;
    row.classList.remove("error");
    row.title = "";
    if (this.putTimer) return;
    this.putTimer = setTimeout(async () => {
      this.putTimer = null;
      const materials = this.pending;
      this.pending = {};
      try {
        await api(sessionPath(this.session, "/params"), { method: "PUT", body: { materials } });
      } catch (e) {
        row.classList.add("error");
        row.title = e.message;
        this.note.textContent = e.message;
      }
    }, kPutMs);
  }
}
