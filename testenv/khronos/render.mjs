// Renders scenes with the Khronos glTF Sample Renderer (npm @khronosgroup/gltf-viewer) in
// headless Chromium (Debian `chromium`, driven by playwright-core), from a page served on
// 127.0.0.1, at the renderer's default IBL quality. Writes OUT/NAME.png (what the canvas
// shows: Khronos PBR Neutral, then pow(1/2.2)) and OUT/NAME.json (the camera it fitted, so
// hdgltf can render the same view).
// Usage: node render.mjs --out DIR --env FILE.hdr --luts DIR [--width W] [--height H]
//          [--gltf-camera] [--env-rotation DEG] NAME=FILE.glb...
// --gltf-camera views through each scene's first camera (the exact-integral spheres,
// testenv/khronos/exact.sh) instead of fitting one; --env-rotation replaces the default 90.
import { createServer } from "node:http";
import { readFileSync, writeFileSync, mkdirSync, existsSync } from "node:fs";
import { dirname, join, resolve, extname } from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

const here = dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const opt = { width: 256, height: 256, scenes: [] };
for (let i = 0; i < args.length; ++i) {
  const a = args[i];
  if (a === "--out") opt.out = args[++i];
  else if (a === "--env") opt.env = args[++i];
  else if (a === "--luts") opt.luts = args[++i];
  else if (a === "--width") opt.width = Number(args[++i]);
  else if (a === "--height") opt.height = Number(args[++i]);
  else if (a === "--gltf-camera") opt.gltfCamera = true;
  else if (a === "--env-rotation") opt.envRotation = Number(args[++i]);
  else if (a.includes("=")) opt.scenes.push(a.split("=", 2));
  else throw new Error(`unknown argument ${a}`);
}
if (!opt.out || !opt.env || !opt.luts || opt.scenes.length === 0) {
  console.error("usage: node render.mjs --out DIR --env FILE.hdr --luts DIR [--width W] [--height H] [--gltf-camera] [--env-rotation DEG] NAME=FILE.glb...");
  process.exit(2);
}
mkdirSync(opt.out, { recursive: true });

// Only these files are served: the page, the renderer's dist/, the scenes, environment, LUTs.
const viewerDist = join(here, "node_modules/@khronosgroup/gltf-viewer/dist");
const files = new Map([
  ["/files/env.hdr", resolve(opt.env)],
  ["/files/lut_ggx.png", resolve(opt.luts, "lut_ggx.png")],
  ["/files/lut_charlie.png", resolve(opt.luts, "lut_charlie.png")],
  ["/files/lut_sheen_E.png", resolve(opt.luts, "lut_sheen_E.png")],
  ["/index.html", join(here, "page.html")],
]);
for (const [name, path] of opt.scenes) files.set(`/files/${name}.glb`, resolve(path));
const types = { ".html": "text/html", ".js": "text/javascript", ".mjs": "text/javascript", ".wasm": "application/wasm",
                ".png": "image/png", ".hdr": "application/octet-stream", ".glb": "model/gltf-binary" };
const server = createServer((req, res) => {
  const url = decodeURIComponent(new URL(req.url, "http://127.0.0.1").pathname);
  let path = files.get(url);
  if (!path && url.startsWith("/viewer/") && !url.includes("..")) path = join(viewerDist, url.slice("/viewer/".length));
  if (!path || !existsSync(path)) { res.writeHead(404); res.end(); return; }
  res.writeHead(200, { "Content-Type": types[extname(path)] || "application/octet-stream" });
  res.end(readFileSync(path));
});
await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
const base = `http://127.0.0.1:${server.address().port}`;

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: ["--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"],
});
let failed = false;
try {
  for (const [name] of opt.scenes) {
    const page = await browser.newPage();
    page.on("console", (m) => { if (m.type() === "error") console.error(`[${name}] ${m.text()}`); });
    await page.goto(`${base}/index.html`);
    await page.waitForFunction(() => window.pageReady === true, null, { timeout: 60000 });
    const t0 = Date.now();
    const r = await page.evaluate((job) => window.renderScene(job), {
      width: opt.width, height: opt.height, scene: `/files/${name}.glb`, environment: "/files/env.hdr",
      luts: { ggx: "/files/lut_ggx.png", charlie: "/files/lut_charlie.png", sheen: "/files/lut_sheen_E.png" },
      gltfCamera: !!opt.gltfCamera, environmentRotation: opt.envRotation });
    const png = Buffer.from(r.png.split(",")[1], "base64");
    writeFileSync(join(opt.out, `${name}.png`), png);
    delete r.png;
    r.renderer = "@khronosgroup/gltf-viewer 1.1.0 (default IBL quality), Chromium + SwiftShader";
    r.width = opt.width;
    r.height = opt.height;
    writeFileSync(join(opt.out, `${name}.json`), JSON.stringify(r, null, 1) + "\n");
    console.log(`${name}: ${opt.width}x${opt.height} in ${((Date.now() - t0) / 1000).toFixed(1)} s (prefilter ${(r.prefilterMs / 1000).toFixed(1)} s)`);
    await page.close();
  }
} catch (e) {
  console.error(`render.mjs: ${e.message}`);
  failed = true;
} finally {
  await browser.close();
  server.close();
}
process.exit(failed ? 1 : 0);
