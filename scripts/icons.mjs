#!/usr/bin/env node
// Draws the page's app icons (www/icons/): the z-plane's unit circle on the page's accent
// colour, with the closed-loop poles as dots inside it. One SVG and PNGs of 192 and 512 px (the
// sizes browsers ask an installable web app for), written by a small PNG encoder here (RGBA,
// 4×4 supersampling), so no image tool is needed:  node scripts/icons.mjs

import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { fileURLToPath } from 'node:url';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const OUT = path.join(ROOT, 'www', 'icons');
const BG = [0x00, 0x72, 0xb2]; // --accent of www/style.css
const FG = [0xff, 0xff, 0xff];
const POLE = [0xff, 0xd1, 0x66];
// In units of the icon's side: the circle inside the maskable safe zone (radius 0.4 of the side).
const CIRCLE = { r: 0.3, width: 0.035 };
// Two real poles and a conjugate pair, in units of the circle's radius.
const POLES = [[0.3, 0.5], [0.3, -0.5], [0.7, 0], [-0.2, 0]].map(([x, y]) => [x * CIRCLE.r, y * CIRCLE.r]);
const POLE_R = 0.045;

/** The colour at (u, v) ∈ [0, 1]², centre (0.5, 0.5). */
function colour(u, v) {
  const x = u - 0.5;
  const y = 0.5 - v;
  if (POLES.some(([px, py]) => Math.hypot(x - px, y - py) <= POLE_R)) return POLE;
  const d = Math.abs(Math.hypot(x, y) - CIRCLE.r);
  if (d <= CIRCLE.width / 2) return FG;
  if ((Math.abs(y) <= 0.006 || Math.abs(x) <= 0.006) && Math.hypot(x, y) <= 0.42) return [0x66, 0xaa, 0xd6];
  return BG;
}

/** CRC-32 of a buffer (the PNG chunk checksum). */
function crc32(buf) {
  let c = ~0;
  for (const b of buf) {
    c ^= b;
    for (let k = 0; k < 8; k++) c = (c >>> 1) ^ (0xedb88320 & -(c & 1));
  }
  return ~c >>> 0;
}

function chunk(type, data) {
  const len = Buffer.alloc(4);
  len.writeUInt32BE(data.length);
  const body = Buffer.concat([Buffer.from(type, 'ascii'), data]);
  const crc = Buffer.alloc(4);
  crc.writeUInt32BE(crc32(body));
  return Buffer.concat([len, body, crc]);
}

/** A PNG of the icon, `n` pixels square. */
function png(n) {
  const S = 4;
  const raw = Buffer.alloc(n * (4 * n + 1));
  for (let j = 0; j < n; j++) {
    raw[j * (4 * n + 1)] = 0;
    for (let i = 0; i < n; i++) {
      const acc = [0, 0, 0];
      for (let a = 0; a < S; a++) for (let b = 0; b < S; b++) {
        const c = colour((i + (a + 0.5) / S) / n, (j + (b + 0.5) / S) / n);
        for (let k = 0; k < 3; k++) acc[k] += c[k];
      }
      const o = j * (4 * n + 1) + 1 + 4 * i;
      for (let k = 0; k < 3; k++) raw[o + k] = Math.round(acc[k] / (S * S));
      raw[o + 3] = 255;
    }
  }
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(n, 0);
  ihdr.writeUInt32BE(n, 4);
  ihdr[8] = 8; // bit depth
  ihdr[9] = 6; // RGBA
  return Buffer.concat([Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]), chunk('IHDR', ihdr), chunk('IDAT', zlib.deflateSync(raw, { level: 9 })), chunk('IEND', Buffer.alloc(0))]);
}

function svg() {
  const hexc = (c) => `#${c.map((x) => x.toString(16).padStart(2, '0')).join('')}`;
  const p = (x) => (x * 100).toFixed(2);
  const dots = POLES.map(([x, y]) => `<circle cx="${p(0.5 + x)}" cy="${p(0.5 - y)}" r="${p(POLE_R)}" fill="${hexc(POLE)}"/>`).join('');
  return `<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100"><rect width="100" height="100" fill="${hexc(BG)}"/>`
    + `<path d="M8 50H92M50 8V92" stroke="#66aad6" stroke-width="1.2"/>`
    + `<circle cx="50" cy="50" r="${p(CIRCLE.r)}" fill="none" stroke="${hexc(FG)}" stroke-width="${p(CIRCLE.width)}"/>${dots}</svg>\n`;
}

fs.mkdirSync(OUT, { recursive: true });
for (const n of [192, 512]) fs.writeFileSync(path.join(OUT, `icon-${n}.png`), png(n));
fs.writeFileSync(path.join(OUT, 'icon.svg'), svg());
console.log(`[icons] ${path.relative(ROOT, OUT)}: icon-192.png, icon-512.png, icon.svg`);
