// End to end, as a person at the machine uses it: the real dextwin-server on 127.0.0.1 (a port
// this test picks, a data directory of its own), the turning scene's recording replayed into it
// by the real `dextwin replay`, and the browser monitor in Debian's headless Chromium driven by
// playwright-core. Each step's screenshot is kept in DEXTWIN_E2E_ARTIFACTS.
//
// Environment (set by tests/e2e/CMakeLists.txt): DEXTWIN_SERVER, DEXTWIN_CLI (binaries),
// DEXTWIN_SCENES (server/scenes), DEXTWIN_SHADERS (shaders/: copied, and the copy edited while
// the server runs), DEXTWIN_E2E_ARTIFACTS (a folder), PLAYWRIGHT_CORE (its index.mjs), CHROMIUM
// (the browser). The environment picked in the page is one the test writes (--environment-dir),
// so the test does not depend on blender-data.

import assert from "node:assert/strict";
import { spawn, spawnSync } from "node:child_process";
import { cpSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import net from "node:net";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { after, before, test } from "node:test";

const env = (name) => {
  const v = process.env[name];
  assert.ok(v, `${name} must be set`);
  return v;
};
const { chromium } = await import(env("PLAYWRIGHT_CORE"));
const artifacts = env("DEXTWIN_E2E_ARTIFACTS");
mkdirSync(artifacts, { recursive: true });

const kFirstFrameMs = 60000;  // page load to first frame, llvmpipe on a loaded 2-core machine
const kStepMs = 30000;        // any later change to show
const kResolutionMm = 0.5;    // the lattice: coarse, so that the replay takes seconds

const work = mkdtempSync(join(tmpdir(), "dextwin-e2e-"));
const dataDir = join(work, "data");
const shaderDir = join(work, "shaders");
const environmentDir = join(work, "environments");  // --environment-dir: e2e-window.hdr
const external = [];  // requests to anywhere but the server
let server = null, port = 0, base = "", browser = null, page = null, profiles = 0;

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.on("error", reject);
    s.listen(0, "127.0.0.1", () => { const p = s.address().port; s.close(() => resolve(p)); });
  });
}

async function waitFor(what, fn, timeoutMs) {
  const end = Date.now() + timeoutMs;
  let last;
  while (Date.now() < end) {
    try { if (await fn()) return; } catch (e) { last = e; }
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}${last ? `: ${last.message}` : ""}`);
}

async function startServer(extra = []) {
  server = spawn(env("DEXTWIN_SERVER"), ["--http", `127.0.0.1:${port}`, "--no-grpc", "--no-demo",
    "--data", dataDir, "--shaders", shaderDir, "--environment-dir", environmentDir,
    "--log-level", "warn", ...extra],
  { stdio: ["ignore", "ignore", "inherit"] });
  const s = server;
  await waitFor("the server's /readyz", async () => {
    assert.equal(s.exitCode, null, "the server exited");
    return (await fetch(`${base}/readyz`)).ok;
  }, 60000);
}

async function stopServer() {
  const s = server;
  server = null;
  if (!s || s.exitCode !== null) return;
  const exited = new Promise((r) => s.once("exit", r));
  s.kill("SIGTERM");
  const timer = setTimeout(() => s.kill("SIGKILL"), 20000);
  await exited;
  clearTimeout(timer);
}

async function json(path, init) {
  const r = await fetch(`${base}${path}`, init);
  assert.ok(r.ok, `${path}: HTTP ${r.status} ${await r.clone().text()}`);
  return r.json();
}

const frames = () => page.evaluate(() => Number(document.getElementById("canvas").dataset.frames || 0));

// Keeps the canvas's pixels in the page (they stay there: 3.7 MB do not cross to the test).
const keepPixels = () => page.evaluate(() => {
  const c = document.getElementById("canvas");
  window.kept = c.getContext("2d").getImageData(0, 0, c.width, c.height);
});
// Compares the canvas with the kept pixels: of all pixels, how many differ by more than
// `threshold` in some channel, how many of those are now red, how many lie in a corner.
const comparePixels = (threshold) => page.evaluate((threshold) => {
  const c = document.getElementById("canvas");
  const now = c.getContext("2d").getImageData(0, 0, c.width, c.height);
  const a = window.kept.data, b = now.data;
  if (a.length !== b.length) return { sizeChanged: true };
  let changed = 0, red = 0, corner = 0;
  for (let i = 0; i < b.length; i += 4) {
    const d = Math.max(Math.abs(a[i] - b[i]), Math.abs(a[i + 1] - b[i + 1]), Math.abs(a[i + 2] - b[i + 2]));
    if (d <= threshold) continue;
    ++changed;
    if (b[i] > b[i + 1] + 60 && b[i] > b[i + 2] + 60) ++red;
    const x = (i / 4) % now.width, y = Math.floor(i / 4 / now.width);
    if ((x < 20 || x >= now.width - 20) && (y < 20 || y >= now.height - 20)) ++corner;
  }
  return { total: b.length / 4, changed, red, corner };
}, threshold);

async function nextFrameAfter(count) {
  await waitFor("a new frame", async () => (await frames()) > count, kStepMs);
  await page.waitForTimeout(400);  // the still frame (q 90) 150 ms after the camera rests
}

const shot = (name) => page.screenshot({ path: join(artifacts, `${name}.png`) });

// An equirectangular environment as Radiance RGBE (.hdr, flat scanlines), 256 x 128 px: a warm
// window 40 degrees high across half the azimuths (radiance 24, 18, 10), a dim blue sky elsewhere
// above the horizon and a dark floor: unlike both the procedural studio and blender-data's.
function writeWindowHdr(file) {
  const width = 256, height = 128;
  const pixels = Buffer.alloc(width * height * 4);
  for (let y = 0; y < height; ++y) {
    const elevation = 90 - (180 * (y + 0.5)) / height;
    for (let x = 0; x < width; ++x) {
      const rgb = elevation > 5 && elevation < 45 && x < width / 2 ? [24, 18, 10]
        : elevation > 0 ? [0.05, 0.08, 0.15] : [0.02, 0.02, 0.02];
      const e = Math.floor(Math.log2(Math.max(...rgb))) + 1;  // the largest is 0.5 ... 1 x 2^e
      const scale = 256 / 2 ** e;
      const i = (y * width + x) * 4;
      for (let c = 0; c < 3; ++c) pixels[i + c] = Math.min(255, Math.floor(rgb[c] * scale));
      pixels[i + 3] = e + 128;
    }
  }
  const header = `#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y ${height} +X ${width}\n`;
  writeFileSync(file, Buffer.concat([Buffer.from(header, "ascii"), pixels]));
}

before(async () => {
  cpSync(env("DEXTWIN_SHADERS"), shaderDir, { recursive: true });
  mkdirSync(environmentDir);
  writeWindowHdr(join(environmentDir, "e2e-window.hdr"));
  port = await freePort();
  base = `http://127.0.0.1:${port}`;
  await startServer();
  const scene = JSON.parse(readFileSync(join(env("DEXTWIN_SCENES"), "turning.json"), "utf8"));
  scene.settings = { ...scene.settings, resolution_mm: kResolutionMm };
  await json("/api/v1/sessions", { method: "POST", headers: { "Content-Type": "application/json" },
                                   body: JSON.stringify({ id: "turning", scene }) });
  const sceneFile = join(work, "turning.json"), recording = join(work, "turning.rec");
  writeFileSync(sceneFile, JSON.stringify(scene));
  const cli = env("DEXTWIN_CLI");
  for (const args of [["record", sceneFile, "--out", recording],
                      ["replay", recording, "--server", base, "--session", "turning", "--speed", "max"]]) {
    const r = spawnSync(cli, args, { encoding: "utf8", timeout: 300000 });
    assert.equal(r.status, 0, `dextwin ${args[0]}: ${r.stderr}`);
  }
  const surfaces = await json("/api/v1/sessions/turning/surfaces");
  assert.equal(surfaces.surfaces.length, 1);
  profiles = surfaces.surfaces[0].profiles;
  assert.ok(profiles >= 2, `${profiles} profiles`);

  browser = await chromium.launch({
    executablePath: env("CHROMIUM"),
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  page.on("pageerror", (e) => console.error("page error:", e.message));
  page.on("request", (r) => {
    if (!r.url().startsWith(base) && !r.url().startsWith("data:")) external.push(r.url());
  });
});

after(async () => {
  await browser?.close();
  await stopServer();
  rmSync(work, { recursive: true, force: true });
});

test("the first frame appears within the bound", async () => {
  const t0 = Date.now();
  await page.goto(`${base}/?session=turning&mode=metal`);
  await waitFor("the first frame", async () => (await frames()) > 0, kFirstFrameMs);
  console.log(`first frame ${Date.now() - t0} ms after the page was asked for`);
  await waitFor("the state live or idle", async () =>
    ["live", "idle"].includes(await page.evaluate(() => document.body.dataset.state)), kStepMs);
  await shot("1-first-frame");
});

test("a drag moves the camera and the next frame differs", async () => {
  await page.waitForTimeout(500);  // the still frame
  await keepPixels();
  const count = await frames();
  const box = await page.locator("#canvas").boundingBox();
  const x = box.x + box.width / 2, y = box.y + box.height / 2;
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let i = 1; i <= 10; ++i) await page.mouse.move(x + 12 * i, y + 4 * i);
  await page.mouse.up();
  await nextFrameAfter(count);
  const d = await comparePixels(24);
  assert.ok(!d.sizeChanged, "the frame size changed");
  console.log(`drag: ${(100 * d.changed / d.total).toFixed(1)} % of the pixels changed`);
  assert.ok(d.changed / d.total > 0.05, `only ${d.changed} of ${d.total} pixels changed`);
  await shot("2-after-drag");
});

test("a parameter change changes the image where that material is", async () => {
  await page.selectOption("#mode", "tool");
  await page.click("#tabs [data-tab=params]");
  const material = page.locator("#params .material", { hasText: "turned" }).first();
  await material.waitFor({ timeout: kStepMs });
  const name = await material.getAttribute("data-material");
  await page.waitForTimeout(1500);  // the tool view's frames
  await keepPixels();
  const count = await frames();
  // Its tool colour to pure red, through the colour picker.
  await material.evaluate((m) => { m.open = true; });
  const picker = material.locator('[data-param="tag_color"] input[type=color]');
  await picker.evaluate((i) => { i.value = "#ff0000"; i.dispatchEvent(new Event("input", { bubbles: true })); });
  await waitFor("the server to hold the colour", async () => {
    const list = await json("/api/v1/sessions/turning/params");
    const m = list.materials.find((x) => x.name === name);
    const tag = m.params.find((p) => p.name === "tag_color").value;
    return tag[0] > 0.99 && tag[1] < 0.01 && tag[2] < 0.01;
  }, kStepMs);
  await nextFrameAfter(count);
  const d = await comparePixels(40);
  assert.ok(!d.sizeChanged, "the frame size changed");
  console.log(`parameter: ${(100 * d.changed / d.total).toFixed(1)} % changed, ` +
              `${(100 * d.red / Math.max(d.changed, 1)).toFixed(1)} % of them red`);
  assert.ok(d.changed / d.total > 0.02, `${d.changed} of ${d.total} pixels changed`);
  // Where it changed is the turned surface, now red; the background stays as it was.
  assert.ok(d.red / d.changed > 0.9, `${d.red} of ${d.changed} changed pixels red`);
  assert.equal(d.corner, 0, "the background's corners changed");
  await shot("3-parameter-red");
});

test("the profile plot has as many series as the session has profiles", async () => {
  await page.click("#tabs [data-tab=surfaces]");
  await waitFor("the profile plot", async () => page.evaluate(() =>
    document.querySelector("#profile-plot canvas") !== null), kStepMs);
  const series = Number(await page.locator("#profile-plot").getAttribute("data-series"));
  assert.equal(series, profiles);
  assert.equal(await page.locator("#profile-angle option").count(), profiles);
  // uPlot drew the series: the plot's canvas has the highlight's red.
  const red = await page.evaluate(() => {
    const c = document.querySelector("#profile-plot canvas");
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] > 180 && d[i + 1] < 80 && d[i + 2] < 80) ++n;
    return n;
  });
  assert.ok(red > 100, `${red} red pixels in the profile plot`);
  await shot("4-profiles");
});

test("a parameter annotated in a shader edited on disk joins the panel", async () => {
  await page.click("#tabs [data-tab=params]");
  const file = join(shaderDir, "surface_shading.glsl");
  const text = readFileSync(file, "utf8");
  const anchor = text.indexOf("uniform float u_roughness");
  assert.ok(anchor >= 0, "surface_shading.glsl declares u_roughness");
  writeFileSync(file, text.slice(0, anchor) +
    'uniform float u_e2e_sheen = 0.25;  // @range(0, 2) @label("E2E sheen")\n' + text.slice(anchor));
  const slider = page.locator('#params [data-material="stock"] [data-param="e2e_sheen"] input[type=range]');
  await slider.waitFor({ state: "attached", timeout: kStepMs });
  assert.equal(await slider.getAttribute("max"), "2");
  assert.equal(Number(await slider.inputValue()), 0.25);
  await shot("5-shader-parameter");
});

test("another environment picked in the list changes the live frame", async () => {
  let count = await frames();
  await page.selectOption("#mode", "metal");
  await nextFrameAfter(count);
  const frame = page.locator("#params [data-frame]");
  const select = frame.locator('select[data-testid="environment"]');
  await select.waitFor({ state: "attached", timeout: kStepMs });
  await frame.evaluate((d) => { d.open = true; });
  const options = await select.locator("option").allTextContents();
  assert.equal(options[0], "procedural");
  assert.ok(options.includes("e2e-window"), `options: ${options.join(", ")}`);
  const from = (await json("/api/v1/sessions/turning/params")).environment.value;
  assert.equal(await select.inputValue(), from);
  assert.notEqual(from, "e2e-window");
  await page.waitForTimeout(1000);  // the metal view's still frame
  await keepPixels();
  count = await frames();
  await select.selectOption("e2e-window");
  await waitFor("the server to hold the environment", async () =>
    (await json("/api/v1/sessions/turning/params")).environment.value === "e2e-window", kStepMs);
  await nextFrameAfter(count);
  const d = await comparePixels(24);
  assert.ok(!d.sizeChanged, "the frame size changed");
  console.log(`environment ${from} -> e2e-window: ${(100 * d.changed / d.total).toFixed(1)} % of the pixels changed`);
  // Measured here: 11 % of the frame (the part; the background stays the same) from interior,
  // the default with blender-data installed.
  assert.ok(d.changed / d.total > 0.05, `only ${d.changed} of ${d.total} pixels changed`);
  assert.equal(await select.inputValue(), "e2e-window");
  await shot("5b-environment");
});

test("the page survives the server stopping and starting again", async () => {
  await page.click("#tabs [data-tab=quality]");
  await stopServer();
  await waitFor("the page to say the server is gone", async () =>
    ["unreachable", "connecting", "gone"].includes(await page.evaluate(() => document.body.dataset.state)), kStepMs);
  await shot("6-server-stopped");
  const count = await frames();
  await startServer();  // the session comes back from its journal
  await waitFor("a frame from the restarted server", async () => (await frames()) > count, kFirstFrameMs);
  await waitFor("the state live or idle", async () =>
    ["live", "idle"].includes(await page.evaluate(() => document.body.dataset.state)), kStepMs);
  const version = Number(await page.locator("#canvas").getAttribute("data-version"));
  assert.equal(version, (await json("/api/v1/sessions/turning")).version);
  await shot("7-server-restarted");
});

const pageState = () => page.evaluate(() => document.body.dataset.state);
const statusText = () => page.locator("#status").textContent();

test("a deleted session is said to be gone", async () => {
  const scene = JSON.parse(readFileSync(join(env("DEXTWIN_SCENES"), "pocket.json"), "utf8"));
  scene.settings = { ...scene.settings, resolution_mm: 1 };
  await json("/api/v1/sessions", { method: "POST", headers: { "Content-Type": "application/json" },
                                   body: JSON.stringify({ id: "short-lived", scene }) });
  await page.goto(`${base}/?session=short-lived`);
  await waitFor("its first frame", async () => (await frames()) > 0, kFirstFrameMs);
  assert.equal(await page.locator("#session option").count(), 2);
  const r = await fetch(`${base}/api/v1/sessions/short-lived`, { method: "DELETE" });
  assert.equal(r.status, 204);
  await waitFor("the state gone", async () => (await pageState()) === "gone", kStepMs);
  assert.match(await statusText(), /gone|deleted/);
  await shot("8-session-gone");
});

test("a missing or wrong token is said so, and the right one shows the part", async () => {
  const tokens = join(work, "tokens");
  writeFileSync(tokens, "control e2e-control-token-0123456789\nview e2e-view-token-0123456789\n");
  await stopServer();
  await startServer(["--token-file", tokens]);
  await page.goto(`${base}/?session=turning`);
  await waitFor("the state denied", async () => (await pageState()) === "denied", kStepMs);
  assert.match(await statusText(), /token/);
  await shot("9-token-missing");
  await page.goto(`${base}/?session=turning&token=e2e-view-token-0123456789`);
  await waitFor("a frame with the view token", async () => (await frames()) > 0, kFirstFrameMs);
  await waitFor("the state live or idle", async () =>
    ["live", "idle"].includes(await pageState()), kStepMs);
  await shot("10-token-given");
});

test("the page asked nothing of any other host", () => {
  assert.deepEqual(external, []);
});
