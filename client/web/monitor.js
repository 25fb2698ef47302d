// The dextwin monitor: a session's live view with its camera, view mode and legend, the quality
// panel, the surface plots and the parameter UI, and what the page says of the connection (live,
// idle, stale, gone, denied, unreachable). Every asset comes from the server that served it.

import { api, ApiError, sessionPath } from "./api.js";
import { showLegend } from "./legend.js";
import { LiveView } from "./live_view.js";
import { ParamsPanel } from "./params_panel.js";
import { QualityPanel } from "./quality_panel.js";
import { SurfacePlots } from "./surface_plots.js";

const $ = (id) => document.getElementById(id);
const kInfoMs = 1000;     // session info (samples/s, versions, legends)
const kFiguresMs = 5000;  // figures (they run on the session's writer)
const kStaleS = 3;        // frames this long behind the model: stale

const canvas = $("canvas"), statusEl = $("status"), stateEl = $("state"), sessionEl = $("session");
const query = new URLSearchParams(location.search);
let session = null, info = null, lastFrameVersion = 0, behindSince = null;
let figuresVersion = null;  // the model version of the figures shown
let frames = 0, connected = false, problem = null;  // problem: {state, text} that overrides

const quality = new QualityPanel($("live"), $("figures"));
const params = new ParamsPanel($("params"), $("params-note"));
const plots = new SurfacePlots({
  note: $("surfaces-note"), surfaceSelect: $("surface"), angleSelect: $("profile-angle"),
  profileBox: $("profile-plot"), heightBox: $("height-plot"),
});
const live = new LiveView(canvas, {
  onOpen: () => { connected = true; update(); },
  onClose: (e) => {
    connected = false;
    if (e.reason) problem = { state: "gone", text: `session ${session}: ${e.reason}` };
    update();
  },
  onFrame: (h) => {
    frames += 1;
    lastFrameVersion = h.version;
    canvas.dataset.frames = String(frames);
    canvas.dataset.version = String(h.version);
    quality.frame(h);
    update();
  },
});

function setState(state, text) {
  stateEl.textContent = state;
  stateEl.className = `state ${state}`;
  statusEl.className = state;
  statusEl.textContent = text;
  document.body.dataset.state = state;
  quality.state = state;
}

function update() {
  if (problem) return setState(problem.state, problem.text);
  if (!connected) return setState("connecting", `session ${session}: connecting…`);
  const h = quality.header;
  if (!h) return setState("connecting", `session ${session}: waiting for the first frame`);
  const base = `${session} · version ${h.version} · batch ${h.sequence} · ${quality.fps().toFixed(1)} fps` +
    (quality.latencyUs ? ` · sample→frame ${(quality.latencyUs / 1000).toFixed(0)} ms` : "");
  if (behindSince !== null && (performance.now() - behindSince) / 1000 > kStaleS) {
    return setState("stale", `${base} · stale: the frames are ${((performance.now() - behindSince) / 1000).toFixed(0)} s behind model version ${info.version}`);
  }
  const idle = quality.idleSeconds();
  if (idle !== null && idle > 5) return setState("idle", `${base} · no new samples for ${idle.toFixed(0)} s`);
  setState("live", base);
}

function explain(e) {
  if (!(e instanceof ApiError)) return { state: "gone", text: String(e) };
  if (e.status === 0) return { state: "unreachable", text: `${e.message}; reconnecting…` };
  if (e.status === 401 || e.status === 403) {
    return { state: "denied", text: `the access token is missing or wrong (${e.message}): open this page as /?token=VIEW_TOKEN` };
  }
  if (e.status === 404) return { state: "gone", text: `session ${session} is gone: ${e.message}` };
  return { state: "gone", text: e.message };
}

async function refreshSessions() {
  let list;
  try {
    list = (await api("/api/v1/sessions")).sessions || [];
  } catch (e) {
    problem = explain(e);
    update();
    return;
  }
  const ids = list.map((s) => s.id);
  const wanted = session || query.get("session") || (ids.includes("demo") ? "demo" : ids[0]);
  sessionEl.textContent = "";
  for (const id of ids) {
    const o = document.createElement("option");
    o.value = o.textContent = id;
    sessionEl.appendChild(o);
  }
  if (wanted && ids.includes(wanted)) sessionEl.value = wanted;
  if (!session && wanted) choose(wanted);
  if (!ids.length) { problem = { state: "gone", text: "the server has no session yet" }; update(); }
}

function choose(id) {
  session = id;
  info = null; lastFrameVersion = 0; behindSince = null; frames = 0;
  figuresVersion = null;
  problem = null;
  quality.reset();
  history.replaceState(null, "", `?${new URLSearchParams({ ...Object.fromEntries(query), session: id })}`);
  live.open(id);
  params.open(id);
  plots.open(id);
  refreshFigures();
}

async function refreshInfo() {
  if (!session) return refreshSessions();
  try {
    info = await api(sessionPath(session), { timeoutMs: 3000 });
    const wasGone = problem !== null;
    problem = null;
    quality.sessionInfo(info);
    if (info.version > lastFrameVersion) behindSince ??= performance.now();
    else behindSince = null;
    if (wasGone) { refreshSessions(); plots.open(session); }
  } catch (e) {
    problem = explain(e);
    if (e.status === 404) refreshSessions();
  }
  quality.render();
  showLegend($("legend"), live.mode, info?.legends, params.list?.materials);
  update();
}

// Figures are worked out on the session's writer: asked for again only when the model changed.
async function refreshFigures() {
  if (!session || (info && info.version === figuresVersion)) return;
  try {
    const f = await api(sessionPath(session, "/figures"), { timeoutMs: 30000 });
    figuresVersion = f.version;
    quality.figures(f);
  } catch { /* said by refreshInfo */ }
}

sessionEl.addEventListener("change", () => choose(sessionEl.value));
$("mode").value = query.get("mode") || "metal";
live.mode = $("mode").value;
$("mode").addEventListener("change", () => { live.setMode($("mode").value); refreshInfo(); });
for (const b of document.querySelectorAll("#presets [data-view]")) {
  b.addEventListener("click", () => {
    live.setView(b.dataset.view);
    for (const o of document.querySelectorAll("#presets [data-view]")) o.classList.toggle("active", o === b);
  });
}
$("reset").addEventListener("click", () => live.reset());
document.addEventListener("keydown", (e) => {
  if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
  const preset = { 1: "iso", 2: "front", 3: "top", 4: "spindle" }[e.key];
  if (preset) document.querySelector(`#presets [data-view=${preset}]`).click();
});
for (const t of document.querySelectorAll("#tabs button")) {
  t.addEventListener("click", () => {
    for (const o of document.querySelectorAll("#tabs button")) o.classList.toggle("active", o === t);
    for (const p of document.querySelectorAll(".tab")) p.hidden = p.id !== `tab-${t.dataset.tab}`;
    if (t.dataset.tab === "surfaces" && session) plots.open(session);
  });
}

setInterval(refreshInfo, kInfoMs);
setInterval(refreshFigures, kFiguresMs);
refreshSessions();
