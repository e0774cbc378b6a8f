#!/usr/bin/env node
// uv_stats.mjs OBJ [OBJ...] [--json] [--res R] [--aspect W:H]
//
// Texture-atlas quality of OBJ files, computed from the file alone (v, vt, f v/vt[/vn];
// polygons fan-triangulated; negative indices allowed), so slitmap's atlas and any peer
// unwrapper are measured the same way. One row per file (a table, or with --json one JSON
// array of objects).
//
// --aspect W:H (or a number W/H): the image the UVs address is W x H texels, not square (slitmap's
// atlas follows its rectangle, e.g. 2048 x 682). Stretch, efficiency and anisotropy are then
// measured in texel space, (U, V) -> (U W/H, V) (scale does not matter: l2 is normalized);
// share, coverage, overlap, flips, charts and seams do not depend on it. Default 1: the unit
// UV square.
//
// Per triangle T: 3D area A3, UV area Auv = |signed UV area|, S the affine map UV -> surface
// with Jacobian columns Ss, St; Gamma >= gamma its singular values.
// - l2: Sander, Snyder, Gortler, Hoppe 2001 "Texture mapping progressive meshes", L2 stretch,
//   normalized: L2(T)^2 = (Gamma^2 + gamma^2)/2 and
//   l2 = sqrt(sum A3 L2(T)^2 / sum A3) * sqrt(sum Auv / sum A3)   (= 1 for an isometry up to
//   scale, > 1 otherwise). Triangles whose UV area is zero (|2 Auv| <= 1e-12 x the square of
//   their longest UV edge) are counted as degenerate_uv and make l2 = inf; l2_finite is the
//   same sum over the others. l2_95: the same over the best 95% of 3D area (triangles sorted
//   by L2(T), the worst 5% of area dropped; normalized by the kept triangles' own areas).
// - share: sum Auv, the part of the unit UV square the triangles cover (U of a periodic map
//   may leave [0,1]: area is invariant, nothing is clipped). share > 1 means overlap.
// - coverage / overlap: R x R samples at texel centres ((i+.5)/R, (j+.5)/R), every triangle
//   rasterized over its bounding box with U taken mod 1 (a triangle is drawn at every integer
//   shift of U that meets [0,1]); V is not wrapped. A sample exactly on an edge belongs to one
//   side only (top-left rule, i.e. a fixed infinitesimal perturbation of the sample, with edge
//   functions computed from canonically ordered endpoints so the two triangles of a shared
//   edge agree bit for bit). coverage = samples covered >= 1 time / R^2, overlap = covered > 1
//   time / R^2.
// - efficiency = min(share, 1) / l2^2 (share_clipped says when share > 1 was clipped): the
//   texel budget a stretch-free, overlap-free atlas of the same image would give, cf. Sander
//   et al.'s "texture efficiency". Uses l2 (inf -> 0); efficiency_finite uses l2_finite.
// - anisotropy: 3D-area-weighted mean of sigma_max/sigma_min of the surface -> UV Jacobian
//   (= Gamma/gamma), over non-degenerate triangles.
// - flipped: triangles with negative signed UV area in the file's face order. If most
//   triangles are negative (the whole atlas is mirrored), the positive ones are counted
//   instead and mirrored = true.
// - mirrored_charts: charts (below) most of whose triangles are negative; folds: triangles
//   against their own chart's majority orientation (a mirrored chart is not folded; a texture
//   on it is a mirror image, which matters for normal maps without per-vertex bitangent signs).
// - charts: connected components of faces joined across edges (shared by exactly two faces
//   in v indices) whose two faces use the same vt index at both ends. seam: total 3D length
//   of such two-face edges whose vt differ on the two sides; seam_rel_sqrt_area = seam /
//   sqrt(total 3D area), seam_rel_diag = seam / bounding-box diagonal. seam_periodic: the
//   part of the seam where the two sides' UVs differ only by one integer shift of U (within
//   1e-6), i.e. invisible with REPEAT in U (slitmap's cut); charts_periodic joins across those.
//   Edges with more than two faces are counted as nonmanifold_edges and joined nowhere.
// - degenerate_3d: triangles of zero 3D area (weight 0 everywhere).
import fs from 'fs';
import path from 'path';
import { fileURLToPath } from 'url';

export function parseObj(text) {
  const P = [];
  const T = [];
  const fv = [];
  const ft = [];
  let noUvCorners = 0;
  let polygons = 0;
  const lines = text.split('\n');
  for (let ln = 0; ln < lines.length; ln++) {
    let line = lines[ln];
    if (line.length < 2) continue;
    const c0 = line.charCodeAt(0);
    if (c0 !== 118 && c0 !== 102) continue; // 'v' 'f'
    const c1 = line.charCodeAt(1);
    if (c0 === 118 && (c1 === 32 || c1 === 9)) {
      const s = line.trim().split(/\s+/);
      P.push(+s[1], +s[2], +s[3]);
    } else if (c0 === 118 && c1 === 116) {
      const s = line.trim().split(/\s+/);
      T.push(+s[1], +(s[2] ?? 0));
    } else if (c0 === 102 && (c1 === 32 || c1 === 9)) {
      const s = line.trim().split(/\s+/);
      const nv = P.length / 3;
      const nt = T.length / 2;
      const vi = [];
      const ti = [];
      for (let k = 1; k < s.length; k++) {
        const tok = s[k];
        if (!tok) continue;
        const parts = tok.split('/');
        let a = parseInt(parts[0], 10);
        if (a < 0) a = nv + a; else a = a - 1;
        let b = parts.length > 1 && parts[1] !== '' ? parseInt(parts[1], 10) : NaN;
        if (Number.isNaN(b)) b = -1; else if (b < 0) b = nt + b; else b = b - 1;
        if (!(a >= 0 && a < nv)) throw new Error(`line ${ln + 1}: vertex index out of range`);
        if (b >= nt) throw new Error(`line ${ln + 1}: texcoord index out of range`);
        vi.push(a);
        ti.push(b);
      }
      if (vi.length < 3) continue;
      if (vi.length > 3) polygons++;
      for (let k = 1; k + 1 < vi.length; k++) {
        fv.push(vi[0], vi[k], vi[k + 1]);
        ft.push(ti[0], ti[k], ti[k + 1]);
        if (ti[0] < 0 || ti[k] < 0 || ti[k + 1] < 0) noUvCorners++;
      }
    }
  }
  return {
    positions: Float64Array.from(P),
    uvs: Float64Array.from(T),
    fv: Int32Array.from(fv),
    ft: Int32Array.from(ft),
    polygons,
    facesWithoutUv: noUvCorners,
  };
}

// Rasterizes the UV triangles into an R x R count grid (saturating at 255).
export function rasterize(uvs, ft, R, valid) {
  const count = new Uint8Array(R * R);
  const nf = ft.length / 3;
  const us = new Float64Array(3);
  const vs = new Float64Array(3);
  for (let f = 0; f < nf; f++) {
    if (valid && !valid[f]) continue;
    let a = ft[3 * f], b = ft[3 * f + 1], c = ft[3 * f + 2];
    const ua = uvs[2 * a], va = uvs[2 * a + 1];
    const ub = uvs[2 * b], vb = uvs[2 * b + 1];
    const uc = uvs[2 * c], vc = uvs[2 * c + 1];
    const sgn = (ub - ua) * (vc - va) - (uc - ua) * (vb - va);
    if (!(sgn !== 0) || !Number.isFinite(sgn)) continue; // zero area covers nothing
    // CCW order
    const ord = sgn > 0 ? [0, 1, 2] : [0, 2, 1];
    const U0 = [ua, ub, uc], V0 = [va, vb, vc];
    const umin = Math.min(ua, ub, uc), umax = Math.max(ua, ub, uc);
    const vmin = Math.min(va, vb, vc), vmax = Math.max(va, vb, vc);
    const j0 = Math.max(0, Math.ceil(vmin * R - 0.5));
    const j1 = Math.min(R - 1, Math.floor(vmax * R - 0.5));
    if (j0 > j1) continue;
    const kmin = Math.ceil(-umax), kmax = Math.floor(1 - umin);
    for (let k = kmin; k <= kmax; k++) {
      for (let q = 0; q < 3; q++) { us[q] = U0[ord[q]] + k; vs[q] = V0[ord[q]]; }
      const i0 = Math.max(0, Math.ceil((umin + k) * R - 0.5));
      const i1 = Math.min(R - 1, Math.floor((umax + k) * R - 0.5));
      if (i0 > i1) continue;
      // Edge e from vertex q to q+1. Canonical endpoints lo, hi (lexicographic), s = +1 when
      // the edge runs lo -> hi. E(p) = s * cross(hi - lo, p - lo); inside is E > 0; at E == 0
      // the sample is inside iff the edge direction (dx, dy) has dy < 0 or (dy == 0, dx > 0).
      const lu = [0, 0, 0], lv = [0, 0, 0], du = [0, 0, 0], dv = [0, 0, 0], es = [0, 0, 0], tie = [false, false, false];
      for (let q = 0; q < 3; q++) {
        const r = (q + 1) % 3;
        let pu = us[q], pv = vs[q], qu = us[r], qv = vs[r];
        let s = 1;
        if (qu < pu || (qu === pu && qv < pv)) { const tu = pu, tv = pv; pu = qu; pv = qv; qu = tu; qv = tv; s = -1; }
        lu[q] = pu; lv[q] = pv; du[q] = qu - pu; dv[q] = qv - pv; es[q] = s;
        const dx = s * du[q], dy = s * dv[q];
        tie[q] = dy < 0 || (dy === 0 && dx > 0);
      }
      for (let j = j0; j <= j1; j++) {
        const y = (j + 0.5) / R;
        const row = j * R;
        for (let i = i0; i <= i1; i++) {
          const x = (i + 0.5) / R;
          let inside = true;
          for (let q = 0; q < 3; q++) {
            const e = es[q] * (du[q] * (y - lv[q]) - dv[q] * (x - lu[q]));
            if (e < 0 || (e === 0 && !tie[q])) { inside = false; break; }
          }
          if (inside && count[row + i] < 255) count[row + i]++;
        }
      }
    }
  }
  return count;
}

export function uvStats(mesh, opts = {}) {
  const R = opts.res ?? 1024;
  const aspect = opts.aspect ?? 1; // image width / height: stretch is measured in texel space
  const { positions: P, uvs: UV, fv, ft } = mesh;
  const nf = fv.length / 3;
  const nv = P.length / 3;
  const A3 = new Float64Array(nf);
  const Auv = new Float64Array(nf);
  const L2sq = new Float64Array(nf); // per-triangle L2(T)^2, inf for degenerate UV
  const aniso = new Float64Array(nf);
  const hasUv = new Uint8Array(nf);
  const degUv = new Uint8Array(nf);
  const orient = new Int8Array(nf); // +1 / -1 signed UV area, 0 degenerate or no UV
  let sumA3 = 0, sumAuv = 0, sumAL2 = 0, sumA3fin = 0, sumAuvFin = 0;
  let sumAniso = 0, sumAnisoW = 0;
  let neg = 0, pos = 0, degenerateUv = 0, degenerate3d = 0, noUv = 0;
  let bmin = [Infinity, Infinity, Infinity], bmax = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < nv; i++) for (let d = 0; d < 3; d++) {
    const x = P[3 * i + d];
    if (x < bmin[d]) bmin[d] = x;
    if (x > bmax[d]) bmax[d] = x;
  }
  for (let f = 0; f < nf; f++) {
    const a = fv[3 * f], b = fv[3 * f + 1], c = fv[3 * f + 2];
    const e1x = P[3 * b] - P[3 * a], e1y = P[3 * b + 1] - P[3 * a + 1], e1z = P[3 * b + 2] - P[3 * a + 2];
    const e2x = P[3 * c] - P[3 * a], e2y = P[3 * c + 1] - P[3 * a + 1], e2z = P[3 * c + 2] - P[3 * a + 2];
    const nx = e1y * e2z - e1z * e2y, ny = e1z * e2x - e1x * e2z, nz = e1x * e2y - e1y * e2x;
    const area3 = 0.5 * Math.hypot(nx, ny, nz);
    A3[f] = area3;
    const ta = ft[3 * f], tb = ft[3 * f + 1], tc = ft[3 * f + 2];
    if (ta < 0 || tb < 0 || tc < 0) { noUv++; continue; }
    hasUv[f] = 1;
    const s1 = aspect * UV[2 * ta], t1 = UV[2 * ta + 1];
    const s2 = aspect * UV[2 * tb], t2 = UV[2 * tb + 1];
    const s3 = aspect * UV[2 * tc], t3 = UV[2 * tc + 1];
    const twoA = (s2 - s1) * (t3 - t1) - (s3 - s1) * (t2 - t1); // in texel-proportional units
    const area2 = 0.5 * Math.abs(twoA);
    Auv[f] = area2;
    sumA3 += area3;
    sumAuv += area2 / aspect; // share: in UV units
    if (!(area3 > 0)) { degenerate3d++; L2sq[f] = 0; continue; }
    const l12 = (s2 - s1) ** 2 + (t2 - t1) ** 2, l13 = (s3 - s1) ** 2 + (t3 - t1) ** 2, l23 = (s3 - s2) ** 2 + (t3 - t2) ** 2;
    const lmax = Math.max(l12, l13, l23);
    if (!(Math.abs(twoA) > 1e-12 * lmax)) {
      degUv[f] = 1;
      degenerateUv++;
      L2sq[f] = Infinity;
      aniso[f] = Infinity;
      continue;
    }
    if (twoA < 0) { neg++; orient[f] = -1; } else { pos++; orient[f] = 1; }
    // Ss = (q1 (t2 - t3) + q2 (t3 - t1) + q3 (t1 - t2)) / 2A ; St = (q1 (s3 - s2) + q2 (s1 - s3) + q3 (s2 - s1)) / 2A
    const q1x = P[3 * a], q1y = P[3 * a + 1], q1z = P[3 * a + 2];
    const q2x = P[3 * b], q2y = P[3 * b + 1], q2z = P[3 * b + 2];
    const q3x = P[3 * c], q3y = P[3 * c + 1], q3z = P[3 * c + 2];
    const Ssx = (q1x * (t2 - t3) + q2x * (t3 - t1) + q3x * (t1 - t2)) / twoA;
    const Ssy = (q1y * (t2 - t3) + q2y * (t3 - t1) + q3y * (t1 - t2)) / twoA;
    const Ssz = (q1z * (t2 - t3) + q2z * (t3 - t1) + q3z * (t1 - t2)) / twoA;
    const Stx = (q1x * (s3 - s2) + q2x * (s1 - s3) + q3x * (s2 - s1)) / twoA;
    const Sty = (q1y * (s3 - s2) + q2y * (s1 - s3) + q3y * (s2 - s1)) / twoA;
    const Stz = (q1z * (s3 - s2) + q2z * (s1 - s3) + q3z * (s2 - s1)) / twoA;
    const A = Ssx * Ssx + Ssy * Ssy + Ssz * Ssz;
    const B = Ssx * Stx + Ssy * Sty + Ssz * Stz;
    const C = Stx * Stx + Sty * Sty + Stz * Stz;
    const disc = Math.sqrt((A - C) * (A - C) + 4 * B * B);
    const G2 = 0.5 * (A + C + disc);
    // gamma^2 = det / Gamma^2 (stable): det = A C - B^2 = (A3 / Auv)^2
    const det = (area3 / area2) ** 2;
    const g2 = det / G2;
    L2sq[f] = 0.5 * (A + C);
    aniso[f] = Math.sqrt(G2 / g2);
    sumAL2 += area3 * L2sq[f];
    sumA3fin += area3;
    sumAuvFin += area2;
    sumAniso += area3 * aniso[f];
    sumAnisoW += area3;
  }
  const l2Finite = sumA3fin > 0 ? Math.sqrt(sumAL2 / sumA3fin) * Math.sqrt(sumAuvFin / sumA3fin) : NaN;
  const l2 = degenerateUv > 0 ? Infinity : l2Finite;

  // best 95% of area
  let l2_95 = NaN;
  {
    const idx = [];
    for (let f = 0; f < nf; f++) if (hasUv[f] && A3[f] > 0) idx.push(f);
    idx.sort((x, y) => L2sq[x] - L2sq[y]);
    let tot = 0;
    for (const f of idx) tot += A3[f];
    let acc = 0, sAL2 = 0, sA3 = 0, sAuv = 0, inf = false;
    for (const f of idx) {
      if (acc >= 0.95 * tot) break;
      acc += A3[f];
      if (!Number.isFinite(L2sq[f])) { inf = true; break; }
      sAL2 += A3[f] * L2sq[f];
      sA3 += A3[f];
      sAuv += Auv[f];
    }
    l2_95 = inf ? Infinity : sA3 > 0 ? Math.sqrt(sAL2 / sA3) * Math.sqrt(sAuv / sA3) : NaN;
  }

  const mirrored = neg > pos;
  const flipped = mirrored ? pos : neg;

  // charts and seams
  const parent = new Int32Array(nf);
  for (let f = 0; f < nf; f++) parent[f] = f;
  const find = (x) => { while (parent[x] !== x) { parent[x] = parent[parent[x]]; x = parent[x]; } return x; };
  const unite = (x, y) => { x = find(x); y = find(y); if (x !== y) parent[x] = y; };
  const parentP = new Int32Array(nf);
  for (let f = 0; f < nf; f++) parentP[f] = f;
  const findP = (x) => { while (parentP[x] !== x) { parentP[x] = parentP[parentP[x]]; x = parentP[x]; } return x; };
  const uniteP = (x, y) => { x = findP(x); y = findP(y); if (x !== y) parentP[x] = y; };
  // half-edges sorted by undirected key
  const nh = 3 * nf;
  const keyLo = new Int32Array(nh), keyHi = new Int32Array(nh);
  for (let h = 0; h < nh; h++) {
    const f = (h / 3) | 0, q = h % 3;
    const a = fv[3 * f + q], b = fv[3 * f + (q + 1) % 3];
    keyLo[h] = Math.min(a, b);
    keyHi[h] = Math.max(a, b);
  }
  const order = new Uint32Array(nh);
  for (let h = 0; h < nh; h++) order[h] = h;
  order.sort((x, y) => keyLo[x] - keyLo[y] || keyHi[x] - keyHi[y]);
  let seam = 0, seamPeriodic = 0, nonmanifoldEdges = 0, boundaryEdges = 0, interiorEdges = 0;
  const cornerUv = (h, vtx) => {
    // vt index of vertex vtx in the face of half-edge h
    const f = (h / 3) | 0;
    for (let q = 0; q < 3; q++) if (fv[3 * f + q] === vtx) return ft[3 * f + q];
    return -1;
  };
  for (let s = 0; s < nh;) {
    let e = s + 1;
    while (e < nh && keyLo[order[e]] === keyLo[order[s]] && keyHi[order[e]] === keyHi[order[s]]) e++;
    const n = e - s;
    const a = keyLo[order[s]], b = keyHi[order[s]];
    if (n === 1) boundaryEdges++;
    else if (n > 2) nonmanifoldEdges++;
    else if (a !== b) {
      interiorEdges++;
      const h1 = order[s], h2 = order[s + 1];
      const f1 = (h1 / 3) | 0, f2 = (h2 / 3) | 0;
      const ta1 = cornerUv(h1, a), tb1 = cornerUv(h1, b), ta2 = cornerUv(h2, a), tb2 = cornerUv(h2, b);
      if (hasUv[f1] && hasUv[f2]) {
        if (ta1 === ta2 && tb1 === tb2) { unite(f1, f2); uniteP(f1, f2); }
        else {
          const len = Math.hypot(P[3 * a] - P[3 * b], P[3 * a + 1] - P[3 * b + 1], P[3 * a + 2] - P[3 * b + 2]);
          seam += len;
          const dua = UV[2 * ta1] - UV[2 * ta2], dva = UV[2 * ta1 + 1] - UV[2 * ta2 + 1];
          const dub = UV[2 * tb1] - UV[2 * tb2], dvb = UV[2 * tb1 + 1] - UV[2 * tb2 + 1];
          const k = Math.round(dua);
          if (Math.abs(dua - k) < 1e-6 && Math.abs(dub - k) < 1e-6 && Math.abs(dva) < 1e-6 && Math.abs(dvb) < 1e-6) {
            seamPeriodic += len;
            uniteP(f1, f2);
          }
        }
      }
    }
    s = e;
  }
  let charts = 0, chartsP = 0;
  const chartNeg = new Int32Array(nf), chartPos = new Int32Array(nf);
  for (let f = 0; f < nf; f++) {
    if (!hasUv[f]) continue;
    if (find(f) === f) charts++;
    if (findP(f) === f) chartsP++;
    const r = find(f);
    if (orient[f] < 0) chartNeg[r]++; else if (orient[f] > 0) chartPos[r]++;
  }
  let mirroredCharts = 0, folds = 0;
  for (let f = 0; f < nf; f++) {
    if (!hasUv[f] || find(f) !== f) continue;
    if (chartNeg[f] > chartPos[f]) mirroredCharts++;
    folds += Math.min(chartNeg[f], chartPos[f]);
  }

  // rasterized coverage / overlap
  const count = rasterize(UV, ft, R, hasUv);
  let c1 = 0, c2 = 0;
  for (let i = 0; i < count.length; i++) { if (count[i] >= 1) c1++; if (count[i] >= 2) c2++; }
  const coverage = c1 / (R * R), overlap = c2 / (R * R);

  const shareClipped = sumAuv > 1 + 1e-9; // (a full single chart sums to 1 up to rounding)
  const effShare = Math.min(sumAuv, 1);
  const efficiency = Number.isFinite(l2) ? effShare / (l2 * l2) : 0;
  const efficiencyFinite = effShare / (l2Finite * l2Finite);
  const diag = Math.hypot(bmax[0] - bmin[0], bmax[1] - bmin[1], bmax[2] - bmin[2]);
  let uvMin = [Infinity, Infinity], uvMax = [-Infinity, -Infinity];
  for (let f = 0; f < nf; f++) {
    if (!hasUv[f]) continue;
    for (let q = 0; q < 3; q++) {
      const t = ft[3 * f + q];
      for (let d = 0; d < 2; d++) {
        const x = UV[2 * t + d];
        if (x < uvMin[d]) uvMin[d] = x;
        if (x > uvMax[d]) uvMax[d] = x;
      }
    }
  }
  return {
    triangles: nf,
    vertices: nv,
    texcoords: UV.length / 2,
    polygons_triangulated: mesh.polygons ?? 0,
    faces_without_uv: noUv,
    area_3d: sumA3,
    bbox_diag: diag,
    uv_bbox: [uvMin, uvMax],
    l2,
    l2_finite: l2Finite,
    l2_95,
    share: sumAuv,
    share_clipped: shareClipped,
    coverage,
    overlap,
    raster_res: R,
    aspect,
    efficiency,
    efficiency_finite: efficiencyFinite,
    anisotropy: sumAnisoW > 0 ? sumAniso / sumAnisoW : NaN,
    flipped,
    mirrored,
    mirrored_charts: mirroredCharts,
    folds,
    degenerate_uv: degenerateUv,
    degenerate_3d: degenerate3d,
    charts,
    charts_periodic: chartsP,
    seam,
    seam_rel_sqrt_area: sumA3 > 0 ? seam / Math.sqrt(sumA3) : NaN,
    seam_rel_diag: diag > 0 ? seam / diag : NaN,
    seam_periodic: seamPeriodic,
    boundary_edges: boundaryEdges,
    interior_edges: interiorEdges,
    nonmanifold_edges: nonmanifoldEdges,
  };
}

export function statsOfFile(file, opts) {
  const mesh = parseObj(fs.readFileSync(file, 'utf8'));
  if (mesh.uvs.length === 0) throw new Error(`${file}: no vt texture coordinates`);
  return { file, ...uvStats(mesh, opts) };
}

function fmt(x, d = 4) {
  if (x === Infinity) return 'inf';
  if (typeof x !== 'number' || Number.isNaN(x)) return 'nan';
  return x.toFixed(d);
}

function main(argv) {
  const files = [];
  let json = false;
  let res = 1024;
  let aspect = 1;
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--json') json = true;
    else if (a === '--res') res = parseInt(argv[++i], 10);
    else if (a === '--aspect') {
      const t = argv[++i] ?? '';
      const m = /^([0-9.eE+-]+)(?:[:/x]([0-9.eE+-]+))?$/.exec(t);
      aspect = m ? (m[2] !== undefined ? +m[1] / +m[2] : +m[1]) : NaN;
    }
    else if (a === '-h' || a === '--help') {
      console.log('usage: uv_stats.mjs OBJ [OBJ...] [--json] [--res R (default 1024)] [--aspect W:H (image width:height, default 1)]');
      return 0;
    } else files.push(a);
  }
  if (files.length === 0 || !(res > 0) || !(aspect > 0)) {
    console.error('usage: uv_stats.mjs OBJ [OBJ...] [--json] [--res R] [--aspect W:H]');
    return 2;
  }
  const rows = [];
  let rc = 0;
  for (const f of files) {
    try { rows.push(statsOfFile(f, { res, aspect })); } catch (e) { console.error(`uv_stats: ${e.message}`); rc = 2; }
  }
  if (json) {
    console.log(JSON.stringify(rows, (k, v) => (typeof v === 'number' && !Number.isFinite(v) ? String(v) : v), 1));
  } else {
    console.log('| file | tris | L2 | L2 95% | share | coverage | overlap | efficiency | anisotropy | flipped | degen UV | charts | seam/sqrt(A) |');
    console.log('|---|---|---|---|---|---|---|---|---|---|---|---|---|');
    for (const r of rows) {
      console.log(`| ${path.basename(r.file)} | ${r.triangles} | ${fmt(r.l2)}${r.degenerate_uv ? ` (finite part ${fmt(r.l2_finite)})` : ''} | ${fmt(r.l2_95)} | ${fmt(r.share)} | ${fmt(r.coverage)} | ${fmt(r.overlap)} | ${fmt(r.efficiency)}${r.share_clipped ? ' (share clipped to 1)' : ''} | ${fmt(r.anisotropy, 3)} | ${r.flipped}${r.mirrored ? ' (mirrored)' : ''} | ${r.degenerate_uv} | ${r.charts}${r.charts_periodic !== r.charts ? ` (${r.charts_periodic} periodic)` : ''} | ${fmt(r.seam_rel_sqrt_area, 3)} |`);
    }
  }
  return rc;
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  process.exitCode = main(process.argv.slice(2));
}
