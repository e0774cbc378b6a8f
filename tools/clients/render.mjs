// Renders a GLB with three.js's GLTFLoader in headless Chromium (Debian's /usr/bin/chromium,
// driven by playwright-core; WebGL through SwiftShader) and writes a PNG screenshot.
// The page and the files are served by this script on 127.0.0.1 (an ephemeral port).
// usage: node render.mjs MODEL.glb OUT.png [SIZE]
import fs from 'fs';
import http from 'http';
import os from 'os';
import path from 'path';
import { fileURLToPath } from 'url';
import { chromium } from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));
const [glb, out, sizeArg] = process.argv.slice(2);
const size = Number(sizeArg || 512);
if (!glb || !out) { console.error('usage: node render.mjs MODEL.glb OUT.png [SIZE]'); process.exit(2); }

const page = `<!doctype html><html><head><style>html,body{margin:0;background:#000}</style>
<script type="importmap">{"imports":{"three":"/three/build/three.module.js","three/addons/":"/three/examples/jsm/"}}</script>
</head><body><script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.setSize(${size}, ${size});
renderer.setClearColor(0x000000, 1);
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.add(new THREE.AmbientLight(0xffffff, 1.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.8);
sun.position.set(0.3, 0.5, 1.0);
scene.add(sun);
new GLTFLoader().load('/model.glb', (gltf) => {
  const obj = gltf.scene;
  scene.add(obj);
  const box = new THREE.Box3().setFromObject(obj);
  const c = box.getCenter(new THREE.Vector3()), s = box.getSize(new THREE.Vector3());
  const r = 0.5 * s.length();
  const camera = new THREE.PerspectiveCamera(35, 1, r * 0.05, r * 20);
  camera.position.set(c.x, c.y, c.z + r / Math.tan(THREE.MathUtils.degToRad(17.5)) * 1.05);
  camera.lookAt(c);
  sun.position.copy(camera.position).add(new THREE.Vector3(r, r, 0));
  renderer.render(scene, camera);
  window.__done = 'ok';
}, undefined, (e) => { window.__done = 'error: ' + e; });
</script></body></html>`;

const types = { '.js': 'text/javascript', '.html': 'text/html', '.glb': 'model/gltf-binary' };
const server = http.createServer((req, res) => {
  const url = decodeURIComponent(req.url.split('?')[0]);
  let file = null;
  if (url === '/' || url === '/index.html') { res.writeHead(200, { 'Content-Type': 'text/html' }); res.end(page); return; }
  if (url === '/model.glb') file = glb;
  else if (url.startsWith('/three/')) file = path.join(here, 'node_modules', url.slice(1));
  if (!file || !fs.existsSync(file)) { res.writeHead(404); res.end(); return; }
  res.writeHead(200, { 'Content-Type': types[path.extname(file)] || 'application/octet-stream' });
  fs.createReadStream(file).pipe(res);
});
await new Promise((r) => server.listen(0, '127.0.0.1', r));
const port = server.address().port;
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'slitmap-chromium-'));
let code = 0;
const context = await chromium.launchPersistentContext(profile, {
  executablePath: '/usr/bin/chromium',
  headless: true,
  viewport: { width: size, height: size },
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic',
         '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  const p = context.pages()[0] || await context.newPage();
  await p.goto(`http://127.0.0.1:${port}/`);
  await p.waitForFunction(() => window.__done, null, { timeout: 60000 });
  const status = await p.evaluate(() => window.__done);
  if (status !== 'ok') { console.error(status); code = 1; }
  else await p.locator('canvas').screenshot({ path: out });
} catch (e) {
  console.error(String(e));
  code = 1;
} finally {
  await context.close();
  server.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
process.exit(code);
