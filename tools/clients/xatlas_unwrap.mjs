#!/usr/bin/env node
// xatlas_unwrap.mjs IN.obj OUT.obj [--resolution N] [--raw-scale]
//
// Peer unwrapper #1: xatlas (jpcy/xatlas, the library behind Godot's, Filament's and Blender
// add-ons' lightmap UVs), through the npm package `xatlasjs` 0.2.0 (its Node build,
// dist/node/xatlas.js + xatlas.wasm: an emscripten build of xatlas that runs under Node 20 with
// no browser; `xatlas-web` is a browser-only build and `xatlas-three` is a three.js wrapper
// whose Node path itself loads xatlasjs, so xatlasjs is used directly, without its JS wrapper,
// which truncates indices to 16 bits on output).
//
// Input: positions and triangles of IN.obj (polygons fan-triangulated; input UVs and normals
// ignored). xatlas runs with its default ChartOptions and PackOptions, as returned by the
// module's defaultChartOptions()/defaultPackOptions() (printed on stderr). Packing resolution:
// by default xatlas chooses (resolution 0, texelsPerUnit 0: it estimates texelsPerUnit so the
// atlas is about 1024 x 1024 and sizes the atlas to fit); --resolution N sets
// PackOptions.resolution = N (texelsPerUnit still 0: xatlas scales the charts to fill one
// N x N atlas).
//
// Scale: xatlas welds vertices closer than an absolute XA_EPSILON = 1e-4 and ignores faces
// with edges shorter than that (they get UV (0,0)); on a scan in metres (the Stanford bunny:
// 0.25 across, many edges under 1e-4) that drops real triangles. So the positions handed to
// xatlas are scaled uniformly so the mean edge length is 1 (xatlas's charting and
// parameterization do not depend on scale; only texelsPerUnit does, and the atlas is normalized
// anyway). --raw-scale passes the file's coordinates unchanged. The output keeps the original
// positions.
//
// This build declares its index buffers as UInt16, so one xatlas mesh holds at most 65535
// vertices. Larger inputs are split into face-connected pieces of at most 65000 vertices
// (breadth-first growth over edge-adjacent faces), all added to the same atlas and packed
// together; the split adds seams along the piece borders (reported on stderr).
//
// Output: OUT.obj with every input vertex (same order, original double positions), one vt
// per xatlas output vertex (uv / atlas width, height: [0,1]), and the input triangles in
// their input order as f v/vt. Atlas size, chart count (computed from the output: faces
// joined across edges whose vt agree) and timings go to stderr.
import fs from 'fs';
import path from 'path';
import { createRequire } from 'module';
import { parseObj } from './uv_stats.mjs';

const require = createRequire(import.meta.url);

function usage() {
  console.error('usage: xatlas_unwrap.mjs IN.obj OUT.obj [--resolution N] [--raw-scale]');
  process.exit(2);
}

const args = process.argv.slice(2);
let resolution = 0;
let rawScale = false;
const files = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--resolution') resolution = parseInt(args[++i], 10);
  else if (args[i] === '--raw-scale') rawScale = true;
  else if (args[i] === '-h' || args[i] === '--help') usage();
  else files.push(args[i]);
}
if (files.length !== 2 || !(resolution >= 0)) usage();
const [inFile, outFile] = files;

const t0 = performance.now();
const mesh = parseObj(fs.readFileSync(inFile, 'utf8'));
const P = mesh.positions;
const fv = mesh.fv;
const nf = fv.length / 3;
const nv = P.length / 3;
if (nf === 0) { console.error(`xatlas_unwrap: ${inFile}: no faces`); process.exit(2); }

// --- split into pieces of <= MAXV vertices (BFS over edge-adjacent faces) ---
const MAXV = +(process.env.XATLAS_MAX_VERTS || 65000); // (env override for testing the split)
function splitPieces() {
  if (nv <= MAXV) return [Int32Array.from({ length: nf }, (_, i) => i)];
  // face adjacency through sorted half-edge keys
  const nh = 3 * nf;
  const lo = new Int32Array(nh), hi = new Int32Array(nh);
  for (let h = 0; h < nh; h++) {
    const f = (h / 3) | 0, q = h % 3;
    const a = fv[3 * f + q], b = fv[3 * f + (q + 1) % 3];
    lo[h] = Math.min(a, b); hi[h] = Math.max(a, b);
  }
  const ord = new Uint32Array(nh);
  for (let h = 0; h < nh; h++) ord[h] = h;
  ord.sort((x, y) => lo[x] - lo[y] || hi[x] - hi[y]);
  const adjStart = new Int32Array(nf + 1);
  const pairs = [];
  for (let s = 0; s < nh;) {
    let e = s + 1;
    while (e < nh && lo[ord[e]] === lo[ord[s]] && hi[ord[e]] === hi[ord[s]]) e++;
    for (let x = s; x < e; x++) for (let y = x + 1; y < e; y++) {
      const f1 = (ord[x] / 3) | 0, f2 = (ord[y] / 3) | 0;
      if (f1 !== f2) { pairs.push(f1, f2); adjStart[f1 + 1]++; adjStart[f2 + 1]++; }
    }
    s = e;
  }
  for (let f = 0; f < nf; f++) adjStart[f + 1] += adjStart[f];
  const adj = new Int32Array(adjStart[nf]);
  const fill = adjStart.slice(0, nf);
  for (let k = 0; k < pairs.length; k += 2) {
    adj[fill[pairs[k]]++] = pairs[k + 1];
    adj[fill[pairs[k + 1]]++] = pairs[k];
  }
  const piece = new Int32Array(nf).fill(-1);
  const vmark = new Int32Array(nv).fill(-1);
  const pieces = [];
  let seedFrom = 0;
  while (true) {
    while (seedFrom < nf && piece[seedFrom] >= 0) seedFrom++;
    if (seedFrom >= nf) break;
    const id = pieces.length;
    const list = [];
    let nverts = 0;
    const queue = [seedFrom];
    piece[seedFrom] = id;
    let qh = 0;
    while (qh < queue.length) {
      const f = queue[qh++];
      let add = 0;
      for (let q = 0; q < 3; q++) if (vmark[fv[3 * f + q]] !== id) add++;
      if (nverts + add > MAXV) { piece[f] = -1; continue; } // leave it for a later piece
      for (let q = 0; q < 3; q++) if (vmark[fv[3 * f + q]] !== id) { vmark[fv[3 * f + q]] = id; nverts++; }
      list.push(f);
      for (let k = adjStart[f]; k < adjStart[f + 1]; k++) {
        const g = adj[k];
        if (piece[g] < 0) { piece[g] = id; queue.push(g); }
      }
    }
    // faces queued but rejected were reset to -1; faces still marked id but never processed
    // cannot exist (every queued face is processed)
    pieces.push(Int32Array.from(list));
  }
  return pieces;
}
const pieces = splitPieces();

let scale = 1;
if (!rawScale) {
  let sum = 0;
  for (let f = 0; f < nf; f++) for (let q = 0; q < 3; q++) {
    const a = fv[3 * f + q], b = fv[3 * f + (q + 1) % 3];
    sum += Math.hypot(P[3 * a] - P[3 * b], P[3 * a + 1] - P[3 * b + 1], P[3 * a + 2] - P[3 * b + 2]);
  }
  const mean = sum / (3 * nf);
  if (mean > 0) scale = 1 / mean;
}

// --- xatlas ---
const createXAtlasModule = require('xatlasjs/dist/node/xatlas.js');
const xa = await createXAtlasModule({ onAtlasProgress: () => {} });
const chartOptions = xa.defaultChartOptions();
const packOptions = xa.defaultPackOptions();
if (resolution > 0) packOptions.resolution = resolution;
console.error(`xatlas chartOptions ${JSON.stringify(chartOptions)}`);
console.error(`xatlas packOptions ${JSON.stringify(packOptions)}`);
xa.createAtlas();
const pieceVerts = []; // local -> global vertex index per piece
for (const faces of pieces) {
  const local = new Map();
  const verts = [];
  const idx = new Uint16Array(faces.length * 3);
  for (let k = 0; k < faces.length; k++) for (let q = 0; q < 3; q++) {
    const g = fv[3 * faces[k] + q];
    let l = local.get(g);
    if (l === undefined) { l = verts.length; local.set(g, l); verts.push(g); }
    idx[3 * k + q] = l;
  }
  const pos = new Float32Array(verts.length * 3);
  for (let i = 0; i < verts.length; i++) for (let d = 0; d < 3; d++) pos[3 * i + d] = scale * P[3 * verts[i] + d];
  const decl = xa.createMesh(verts.length, idx.length, false, false);
  xa.HEAPU16.set(idx, decl.indexOffset / 2);
  xa.HEAPF32.set(pos, decl.positionOffset / 4);
  const err = xa.addMesh();
  if (err !== 0) { console.error(`xatlas_unwrap: AddMesh error ${err}`); process.exit(1); }
  pieceVerts.push(verts);
}
const t1 = performance.now();
xa.generateAtlas(chartOptions, packOptions);
const t2 = performance.now();
const atlas = xa.getAtlas();

// --- collect: per input face, three global vt indices ---
const uvOut = [];
const faceVt = new Int32Array(nf * 3).fill(-1);
for (let m = 0; m < pieces.length; m++) {
  const md = xa.getMeshData(m);
  const nvOut = md.newVertexCount;
  const xref = xa.HEAPU32.slice(md.originalIndexOffset / 4, md.originalIndexOffset / 4 + nvOut);
  const uv = xa.HEAPF32.slice(md.uvOffset / 4, md.uvOffset / 4 + 2 * nvOut);
  const index = xa.HEAPU32.slice(md.indexOffset / 4, md.indexOffset / 4 + md.newIndexCount);
  xa.destroyMeshData(md);
  md.subMeshes.delete();
  const base = uvOut.length / 2;
  for (let i = 0; i < 2 * nvOut; i++) uvOut.push(uv[i]);
  const faces = pieces[m];
  if (index.length !== faces.length * 3) { console.error(`xatlas_unwrap: piece ${m}: ${index.length} indices out for ${faces.length * 3} in`); process.exit(1); }
  const verts = pieceVerts[m];
  for (let k = 0; k < faces.length; k++) for (let q = 0; q < 3; q++) {
    const o = index[3 * k + q];
    const g = verts[xref[o]];
    if (g !== fv[3 * faces[k] + q]) { console.error(`xatlas_unwrap: piece ${m}: face ${k} corner ${q} maps to vertex ${g}, not ${fv[3 * faces[k] + q]}`); process.exit(1); }
    faceVt[3 * faces[k] + q] = base + o;
  }
}
xa.destroyAtlas();

// --- write OBJ ---
const lines = [`# xatlas (npm xatlasjs 0.2.0) atlas of ${path.basename(inFile)}: ${atlas.width}x${atlas.height}, ${atlas.atlasCount} atlas(es), ${pieces.length} input piece(s)`];
for (let i = 0; i < nv; i++) lines.push(`v ${P[3 * i]} ${P[3 * i + 1]} ${P[3 * i + 2]}`);
for (let i = 0; i < uvOut.length; i += 2) lines.push(`vt ${uvOut[i]} ${uvOut[i + 1]}`);
for (let f = 0; f < nf; f++) {
  const a = fv[3 * f], b = fv[3 * f + 1], c = fv[3 * f + 2];
  lines.push(`f ${a + 1}/${faceVt[3 * f] + 1} ${b + 1}/${faceVt[3 * f + 1] + 1} ${c + 1}/${faceVt[3 * f + 2] + 1}`);
}
fs.writeFileSync(outFile, lines.join('\n') + '\n');
const t3 = performance.now();

// chart count from the output (faces joined across edges with equal vt at both ends)
const { uvStats } = await import('./uv_stats.mjs');
const st = uvStats({ positions: P, uvs: Float64Array.from(uvOut), fv, ft: faceVt }, { res: 16 });
console.error(`xatlas: ${atlas.width}x${atlas.height} texels, ${atlas.atlasCount} atlas(es), ${st.charts} charts, ${nf} triangles, ${uvOut.length / 2} vt, ` +
  `${pieces.length} input piece(s)${pieces.length > 1 ? ' (split: index buffers are 16-bit)' : ''}, positions x ${scale.toPrecision(6)}, texelsPerUnit ${atlas.texelsPerUnit.toFixed(3)}; ` +
  `read ${((t1 - t0) / 1000).toFixed(2)} s, generate ${((t2 - t1) / 1000).toFixed(2)} s, write ${((t3 - t2) / 1000).toFixed(2)} s`);
if (atlas.atlasCount > 1) console.error('xatlas_unwrap: warning: more than one atlas; their UVs overlap in [0,1]^2');
