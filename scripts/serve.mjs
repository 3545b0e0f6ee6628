#!/usr/bin/env node
// A tiny dependency-free static server for the repository root, for trying the page locally:
//   node scripts/serve.mjs            (PORT=8000 by default; the next free port if it is busy)
//   PORT=0 node scripts/serve.mjs     (any free port; the line printed names it)
// It serves GET/HEAD only, redirects / to /www/, refuses paths outside the root and dot-files
// (.git, .ci), and sends the MIME types the page needs (text/javascript, application/wasm).

import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const HOST = '127.0.0.1';
const PORT_TRIES = 20;

const MIME = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.wasm': 'application/wasm',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
  '.ico': 'image/x-icon',
  '.txt': 'text/plain; charset=utf-8',
  '.csv': 'text/csv; charset=utf-8',
  '.md': 'text/plain; charset=utf-8',
  '.ts': 'text/plain; charset=utf-8',
};

/** Sends a short plain-text response. */
function sendText(res, status, text, headers = {}) {
  res.writeHead(status, { 'Content-Type': 'text/plain; charset=utf-8', ...headers });
  res.end(text);
}

/** Maps a URL path to a file under ROOT, or null when it is outside the root or hidden. */
function resolvePath(urlPath) {
  let decoded;
  try {
    decoded = decodeURIComponent(urlPath);
  } catch {
    return null;
  }
  if (decoded.includes('\0')) return null;
  const segments = decoded.split(/[/\\]+/).filter(Boolean);
  if (segments.some((s) => s.startsWith('.'))) return null; // also rejects '..'
  const file = path.resolve(ROOT, ...segments);
  const rel = path.relative(ROOT, file);
  if (rel.startsWith('..') || path.isAbsolute(rel)) return null;
  return file;
}

/** Handles one request. */
function handle(req, res) {
  if (req.method !== 'GET' && req.method !== 'HEAD') {
    sendText(res, 405, 'method not allowed\n', { Allow: 'GET, HEAD' });
    return;
  }
  const url = new URL(req.url ?? '/', `http://${HOST}`);
  if (url.pathname === '/') {
    res.writeHead(302, { Location: '/www/' });
    res.end();
    return;
  }
  let file = resolvePath(url.pathname);
  if (!file) {
    sendText(res, 404, 'not found\n');
    return;
  }
  fs.stat(file, (err, stat) => {
    if (!err && stat.isDirectory()) {
      if (!url.pathname.endsWith('/')) {
        res.writeHead(301, { Location: `${url.pathname}/${url.search}` });
        res.end();
        return;
      }
      file = path.join(file, 'index.html');
    }
    fs.readFile(file, (readErr, body) => {
      if (readErr) {
        sendText(res, 404, 'not found\n');
        return;
      }
      const type = MIME[path.extname(file).toLowerCase()] ?? 'application/octet-stream';
      res.writeHead(200, { 'Content-Type': type, 'Content-Length': body.length, 'Cache-Control': 'no-cache' });
      res.end(req.method === 'HEAD' ? undefined : body);
    });
  });
}

/** Listens on `port`, or on the next ports when it is busy. */
function listen(server, port, triesLeft) {
  const onError = (err) => {
    if (err.code === 'EADDRINUSE' && port !== 0 && triesLeft > 1) {
      listen(server, port + 1, triesLeft - 1);
    } else {
      console.error(`ddpp: cannot listen on ${HOST}:${port}: ${err.message}`);
      process.exit(1);
    }
  };
  server.once('error', onError);
  server.listen(port, HOST);
  server.once('listening', () => server.off('error', onError));
}

const requested = process.env.PORT === undefined || process.env.PORT === '' ? 8000 : Number(process.env.PORT);
if (!Number.isInteger(requested) || requested < 0 || requested > 65535) {
  console.error(`ddpp: PORT must be an integer between 0 and 65535 (got "${process.env.PORT}")`);
  process.exit(1);
}
const server = http.createServer(handle);
server.once('listening', () => console.log(`ddpp is running at http://${HOST}:${server.address().port}/www/`));
listen(server, requested, PORT_TRIES);
