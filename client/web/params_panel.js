// ParamsPanel: the paper's automatic parameter UI — a control per shader parameter, for the frame
// and for every material the session's surfaces have, built from GET /params (name, type, range,
// label, default, value): sliders for ranges, colour pickers for colours, a box for a switch,
// fields for vectors and unbounded numbers; at the top of the frame's, a list of the
// environments (GET's "environment": its options, the value, an error when the last one asked
// for could not be made). A change is PUT at once (coalesced to one request per kPutMs); the list
// is read again every kRefreshMs, and the controls are rebuilt when it changed (a shader reloaded
// with other parameters, a new tool cut, an environment installed).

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

// The groups of parameters a list has: the frame's (PUT as "frame", with the environment), then
// each material's.
function groups(list) {
  const out = [];
  if ((list.frame && (list.frame.params || []).length) || list.environment) {
    out.push({ key: "frame", title: "frame", params: list.frame?.params || [] });
  }
  for (const m of list.materials || []) out.push({ key: `materials/${m.name}`, title: m.name, params: m.params || [] });
  return out;
}

function shape(list) {
  return JSON.stringify({
    revision: list.shader_revision ?? null,
    environments: list.environment?.options ?? null,
    groups: groups(list).map((g) => [g.key, g.params.map((p) => [p.name, p.type, p.min, p.max, p.label])]),
  });
}

const kComponents = { vec2: 2, vec3: 3, vec4: 4 };

export class ParamsPanel {
  constructor(root, note) {
    this.root = root;
    this.note = note;
    this.session = null;
    this.list = null;
    this.shape = "";
    this.controls = new Map();  // "group/param" -> {set(value)}
    this.pending = {};          // the PUT body being gathered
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
      for (const g of groups(list)) {
        for (const p of g.params) this.controls.get(`${g.key}/${p.name}`)?.set(p.value);
      }
      if (list.environment) this.controls.get("environment")?.set(list.environment);
    }
    this.note.textContent = `${(list.materials || []).length} materials · shader revision ` +
      `${list.shader_revision ?? 0} · changes apply to every viewer` +
      (list.environment?.error ? ` · ${list.environment.error}` : "");
  }

  build(list) {
    this.root.textContent = "";
    this.controls.clear();
    const all = groups(list);
    for (const g of all) {
      const box = document.createElement("details");
      box.className = "material";
      if (g.key === "frame") box.dataset.frame = "";
      else box.dataset.material = g.title;
      box.open = all.length <= 4;
      const title = document.createElement("summary");
      title.textContent = g.title;
      box.appendChild(title);
      if (g.key === "frame" && list.environment) box.appendChild(this.environmentControl(list.environment));
      for (const p of g.params) box.appendChild(this.control(g.key, p));
      this.root.appendChild(box);
    }
  }

  // The environment: a list of what the server has installed (and a file the session was given),
  // PUT as {"environment": NAME} on change.
  environmentControl(env) {
    const row = document.createElement("div");
    row.className = "param";
    row.dataset.param = "environment";
    const label = document.createElement("label");
    label.textContent = env.label || "Environment";
    label.title = "environment: procedural (the built-in studio), an HDRI installed on the server, or a file";
    row.appendChild(label);
    const select = document.createElement("select");
    select.dataset.testid = "environment";
    for (const name of env.options || []) {
      const o = document.createElement("option");
      o.value = o.textContent = name;
      select.appendChild(o);
    }
    let busy = false;
    select.addEventListener("focus", () => { busy = true; });
    select.addEventListener("blur", () => { busy = false; });
    select.addEventListener("change", () => this.put("environment", "environment", select.value, row));
    row.appendChild(select);
    row.appendChild(document.createElement("span"));
    const set = (e) => {
      if (!busy) select.value = e.value;
      row.classList.toggle("error", Boolean(e.error));
      row.title = e.error || "";
    };
    set(env);
    this.controls.set("environment", { set });
    return row;
  }

  control(group, p) {
    const row = document.createElement("div");
    row.className = "param";
    row.dataset.param = p.name;
    const label = document.createElement("label");
    label.textContent = p.label || p.name;
    const bounded = typeof p.min === "number" && typeof p.max === "number";
    label.title = `${p.name} (${p.type}${bounded ? `, ${p.min} … ${p.max}` : ""}` +
      `${p.default === undefined ? "" : `, default ${JSON.stringify(p.default)}`})`;
    row.appendChild(label);
    const shown = document.createElement("span");
    let busy = false;
    let set;
    const change = (value) => this.put(group, p.name, value, row);
    if (p.type === "color" || p.type === "color4") {
      // A colour picker for the colour; a colour4's alpha is kept as it is.
      const input = document.createElement("input");
      input.type = "color";
      let alpha = [];
      input.addEventListener("input", () => change([...hexToLinear(input.value), ...alpha]));
      set = (v) => {
        if (busy) return;
        input.value = linearToHex(v.slice(0, 3));
        alpha = v.slice(3);
        shown.textContent = input.value;
      };
      input.addEventListener("focus", () => { busy = true; });
      input.addEventListener("blur", () => { busy = false; });
      row.appendChild(input);
    } else if (p.type === "bool") {
      const input = document.createElement("input");
      input.type = "checkbox";
      input.addEventListener("change", () => change(input.checked));
      set = (v) => { input.checked = Boolean(v); };
      row.appendChild(input);
    } else if (kComponents[p.type] || !bounded) {
      const n = kComponents[p.type] || 1;
      const box = document.createElement("span");
      box.className = "vec3";
      const read = () => (n === 1 ? Number(inputs[0].value) : inputs.map((x) => Number(x.value)));
      const inputs = [...Array(n).keys()].map(() => {
        const i = document.createElement("input");
        i.type = "number"; i.step = p.type === "int" ? 1 : "any";
        if (bounded) { i.min = p.min; i.max = p.max; }
        i.addEventListener("change", () => change(read()));
        i.addEventListener("focus", () => { busy = true; });
        i.addEventListener("blur", () => { busy = false; });
        box.appendChild(i);
        return i;
      });
      set = (v) => { if (!busy) [v].flat().forEach((x, k) => { inputs[k].value = x; }); };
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
    this.controls.set(`${group}/${p.name}`, { set });
    return row;
  }

  put(group, name, value, row) {
    if (group === "environment") this.pending.environment = value;
    else if (group === "frame") (this.pending.frame ||= {})[name] = value;
    else ((this.pending.materials ||= {})[group.slice("materials/".length)] ||= {})[name] = value;
    row.classList.remove("error");
    row.title = "";
    if (this.putTimer) return;
    this.putTimer = setTimeout(async () => {
      this.putTimer = null;
      const body = this.pending;
      this.pending = {};
      try {
        await api(sessionPath(this.session, "/params"), { method: "PUT", body });
      } catch (e) {
        row.classList.add("error");
        row.title = e.message;
        this.note.textContent = e.message;
      }
    }, kPutMs);
  }
}
