// node --test tools/clients/   (checks of uv_stats.mjs on tiny synthetic OBJs, values by hand)
import test from 'node:test';
import assert from 'node:assert/strict';
import fs from 'fs';
import os from 'os';
import path from 'path';
import { execFileSync } from 'child_process';
import { fileURLToPath } from 'url';
import { parseObj, uvStats } from './uv_stats.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const stats = (text, opts = { res: 64 }) => uvStats(parseObj(text), opts);
const close = (a, b, tol = 1e-9) => assert.ok(Math.abs(a - b) <= tol, `${a} != ${b}`);

// unit square, two triangles, UV = (x, y)
const square = `v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n`;

test('isometric unit square: L2 = 1, efficiency = 1, full coverage, no overlap, 1 chart', () => {
  const r = stats(square);
  assert.equal(r.triangles, 2);
  close(r.l2, 1);
  close(r.l2_95, 1);
  close(r.share, 1);
  close(r.efficiency, 1);
  close(r.anisotropy, 1);
  assert.equal(r.coverage, 1);
  assert.equal(r.overlap, 0); // the diagonal passes through texel centres at R = 64: counted once
  assert.equal(r.flipped, 0);
  assert.equal(r.mirrored, false);
  assert.equal(r.charts, 1);
  assert.equal(r.seam, 0);
  assert.equal(r.degenerate_uv, 0);
});

test('scaled isometry (UV = 0.5 x position) still has L2 = 1; share = 1/4', () => {
  const r = stats(square.replace(/vt 1 0/, 'vt 0.5 0').replace(/vt 1 1/, 'vt 0.5 0.5').replace(/vt 0 1/, 'vt 0 0.5'));
  close(r.l2, 1);
  close(r.share, 0.25);
  close(r.efficiency, 0.25);
  close(r.coverage, 0.25);
});

test('square 1 x 0.5 in 3D mapped onto the unit UV square (2x in V): L2^2 = 1.25, efficiency 0.8, anisotropy 2', () => {
  // S: UV -> 3D, Ss = (1, 0, 0), St = (0, 0.5, 0): L2(T)^2 = (1 + 0.25)/2 = 0.625;
  // normalized L2^2 = 0.625 * (sum Auv / sum A3) = 0.625 * 2 = 1.25
  const r = stats(square.replace('v 1 1 0', 'v 1 0.5 0').replace('v 0 1 0', 'v 0 0.5 0'));
  close(r.l2, Math.sqrt(1.25));
  close(r.efficiency, 0.8);
  close(r.anisotropy, 2);
  close(r.share, 1);
});

test('--aspect: the 1 x 0.5 rectangle on the unit UV square is isometric in a 2:1 image', () => {
  const rect = square.replace('v 1 1 0', 'v 1 0.5 0').replace('v 0 1 0', 'v 0 0.5 0');
  const r = stats(rect, { res: 64, aspect: 2 });
  close(r.l2, 1);
  close(r.efficiency, 1);
  close(r.anisotropy, 1);
  close(r.share, 1); // share is in UV units, independent of the image aspect
  assert.equal(r.coverage, 1);
  // and the same 2:1 image for the unit square: texel-space stretch 2 in U
  const q = stats(square, { res: 64, aspect: 2 });
  close(q.anisotropy, 2);
  close(q.l2, Math.sqrt(1.25));
});

test('unit square with UV stretched 2x in U (UV square [0,2] x [0,1]): L2 = sqrt(1.25), share 2 clipped', () => {
  const r = stats(square.replace('vt 1 0', 'vt 2 0').replace('vt 1 1', 'vt 2 1'));
  // Ss = (0.5, 0, 0), St = (0, 1, 0): L2(T)^2 = 0.625; sum Auv / sum A3 = 2 -> L2^2 = 1.25
  close(r.l2, Math.sqrt(1.25));
  close(r.share, 2);
  assert.equal(r.share_clipped, true);
  close(r.efficiency, 1 / 1.25);
  close(r.anisotropy, 2);
  // U taken mod 1: the [0,2] square covers every texel twice
  assert.equal(r.coverage, 1);
  assert.equal(r.overlap, 1);
});

test('a flipped triangle is counted; a mirrored atlas counts the minority', () => {
  // second triangle's UVs mirrored in U: it overlaps nothing new but is flipped
  const oneFlip = `v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 1 1\nvt 1 0\nf 1/1 2/2 3/3\nf 1/1 3/3 4/6\n`;
  const r = stats(oneFlip);
  assert.equal(r.flipped + (r.mirrored ? 1 : 0) >= 1, true);
  // with 2 triangles, 1 each way: not mirrored (majority is not negative), 1 flipped
  assert.equal(r.mirrored, false);
  assert.equal(r.flipped, 1);
  // whole square mirrored (U -> 1 - U): every triangle negative -> mirrored, 0 flipped
  const mir = square.replace('vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1', 'vt 1 0\nvt 0 0\nvt 0 1\nvt 1 1');
  const m = stats(mir);
  assert.equal(m.mirrored, true);
  assert.equal(m.flipped, 0);
  close(m.l2, 1);
  assert.equal(m.coverage, 1);
  assert.equal(m.overlap, 0);
  // three triangles, two negative: mirrored, the positive one is the flipped one
  const three = `v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 0 0\nv 6 0 0\nv 5 1 0\nv 9 0 0\nv 10 0 0\nv 9 1 0\n` +
    `vt 0 0\nvt 0.2 0\nvt 0 0.2\nvt 0.5 0\nvt 0.3 0\nvt 0.5 0.2\nvt 0.9 0\nvt 0.7 0\nvt 0.9 0.2\n` +
    `f 1/1 2/2 3/3\nf 4/4 5/5 6/6\nf 7/7 8/8 9/9\n`;
  const t = stats(three);
  assert.equal(t.mirrored, true);
  assert.equal(t.flipped, 1);
  assert.equal(t.charts, 3);
  assert.equal(t.mirrored_charts, 2); // each triangle is its own chart
  assert.equal(t.folds, 0);
  assert.equal(r.charts, 1); // the flipped triangle shares vt 1 and 3 (edge 1-3): one chart, one fold
  assert.equal(r.folds, 1);
});

test('two overlapping triangles: overlap fraction and share > coverage', () => {
  // two separate 3D triangles both mapped to the lower-left half of the UV square
  const two = `v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\nf 4/1 5/2 6/3\n`;
  const r = stats(two, { res: 256 });
  close(r.share, 1);
  close(r.l2, 1);
  // 256 x 256 texel centres strictly below the diagonal x + y < 1: 255*256/2 = 32640, plus the
  // 0 centres on it (x + y = (i + j + 1)/256 = 1 needs i + j = 255: 256 of them, owned by the
  // half-open rule: x + y = 1 is this triangle's hypotenuse with direction (-1, 1): dy > 0, so
  // not owned). Coverage = overlap = 32640 / 65536.
  close(r.coverage, 32640 / 65536, 1e-12);
  close(r.overlap, 32640 / 65536, 1e-12);
  assert.equal(r.charts, 2); // no shared v edge
});

test('seam: a square cut along its diagonal into two UV islands', () => {
  // triangles share the 3D edge 1-3 but use different vt there
  const cut = `v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n` +
    `vt 0 0\nvt 0.5 0\nvt 0.5 0.5\nvt 0.5 0.5\nvt 1 1\nvt 0.5 1\n` +
    `f 1/1 2/2 3/3\nf 1/4 3/5 4/6\n`;
  const r = stats(cut);
  assert.equal(r.charts, 2);
  close(r.seam, Math.SQRT2);
  close(r.seam_rel_sqrt_area, Math.SQRT2);
  close(r.seam_rel_diag, 1);
  assert.equal(r.seam_periodic, 0);
  close(r.l2, 1);
  close(r.share, 0.25);
});

test('periodic seam: a cylinder strip whose U wraps is 1 chart modulo the integer shift', () => {
  // 4 quads around a square tube (perimeter 4, height 1), U = arclength / 4, V = z; the last
  // column's vertices reuse the first positions with U = 1 (a seam invisible with REPEAT)
  const pts = [[0, 0], [1, 0], [1, 1], [0, 1]];
  let s = '';
  for (const z of [0, 1]) for (const [x, y] of pts) s += `v ${x} ${y} ${z}\n`;
  for (const z of [0, 1]) for (let k = 0; k <= 4; k++) s += `vt ${k / 4} ${z}\n`;
  for (let k = 0; k < 4; k++) {
    const a = k + 1, b = ((k + 1) % 4) + 1, c = b + 4, d = a + 4; // v
    const ta = k + 1, tb = k + 2, tc = tb + 5, td = ta + 5;
    s += `f ${a}/${ta} ${b}/${tb} ${c}/${tc}\nf ${a}/${ta} ${c}/${tc} ${d}/${td}\n`;
  }
  const r = stats(s, { res: 64 });
  // Ss = 4 along the tube, St = 1 up: L2(T)^2 = (16 + 1)/2; sum Auv / sum A3 = 1/4
  close(r.l2, Math.sqrt(8.5 / 4));
  close(r.anisotropy, 4);
  assert.equal(r.charts, 1);
  close(r.seam, 1); // the closing vertical edge
  close(r.seam_periodic, 1);
  assert.equal(r.charts_periodic, 1);
  assert.equal(r.coverage, 1);
  assert.equal(r.overlap, 0);
});

test('U taken mod 1: a square shifted by +0.5 in U still covers the image exactly once', () => {
  const r = stats(square.replace(/vt (\d) /g, (m, u) => `vt ${+u + 0.5} `), { res: 64 });
  assert.equal(r.coverage, 1);
  assert.equal(r.overlap, 0);
  close(r.l2, 1);
});

test('zero UV area gives L2 = inf and degenerate_uv; L2 of the rest is finite', () => {
  const deg = square + `v 2 0 0\nvt 1 0.5\nf 2/2 5/5 3/3\n`;
  // third triangle: UV (1,0) (1,0.5) (1,1): collinear
  const r = stats(deg);
  assert.equal(r.degenerate_uv, 1);
  assert.equal(r.l2, Infinity);
  close(r.l2_finite, 1);
  assert.equal(r.efficiency, 0);
});

test('OBJ forms: quads fan-triangulated, v/vt/vn, negative indices', () => {
  const q = `v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf -4/-4/1 -3/-3/1 -2/-2/1 -1/-1/1\n`;
  const r = stats(q);
  assert.equal(r.triangles, 2);
  assert.equal(r.polygons_triangulated, 1);
  close(r.l2, 1);
  assert.equal(r.charts, 1);
  assert.equal(r.coverage, 1);
  assert.equal(r.overlap, 0);
});

test('fine fan of many triangles: no double counting on shared edges and vertices', () => {
  // a regular 2D grid triangulation of the unit square, UV = position, many samples on edges
  const n = 8;
  let s = '';
  for (let j = 0; j <= n; j++) for (let i = 0; i <= n; i++) s += `v ${i / n} ${j / n} 0\nvt ${i / n} ${j / n}\n`;
  const id = (i, j) => j * (n + 1) + i + 1;
  for (let j = 0; j < n; j++) for (let i = 0; i < n; i++) {
    const a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
    if ((i + j) % 2) s += `f ${a}/${a} ${b}/${b} ${c}/${c}\nf ${a}/${a} ${c}/${c} ${d}/${d}\n`;
    else s += `f ${a}/${a} ${b}/${b} ${d}/${d}\nf ${b}/${b} ${c}/${c} ${d}/${d}\n`;
  }
  for (const res of [16, 17, 64]) {
    const r = stats(s, { res });
    assert.equal(r.coverage, 1, `res ${res}`);
    assert.equal(r.overlap, 0, `res ${res}`);
  }
  // shifted by half a texel of R = 16: every grid vertex sits exactly on a texel centre, and
  // the last column wraps (U mod 1); each centre still belongs to exactly one triangle
  const shifted = s.replace(/^vt (\S+) (\S+)$/gm, (m, u, v) => `vt ${+u + 1 / 32} ${+v + 1 / 32}`);
  const r = stats(shifted, { res: 16 });
  assert.equal(r.coverage, 1);
  assert.equal(r.overlap, 0);
});

test('CLI prints a table row and JSON', () => {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'uvstats-'));
  const f = path.join(dir, 'sq.obj');
  fs.writeFileSync(f, square);
  const out = execFileSync(process.execPath, [path.join(here, 'uv_stats.mjs'), f, '--json', '--res', '32'], { encoding: 'utf8' });
  const j = JSON.parse(out);
  assert.equal(j.length, 1);
  close(j[0].l2, 1);
  const table = execFileSync(process.execPath, [path.join(here, 'uv_stats.mjs'), f], { encoding: 'utf8' });
  assert.match(table, /\| sq\.obj \| 2 \| 1\.0000 \|/);
  fs.rmSync(dir, { recursive: true });
});
