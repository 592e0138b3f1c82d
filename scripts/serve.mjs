// A static file server for web/dist (or any folder) on 127.0.0.1, with the MIME types
// the app needs (application/wasm, application/manifest+json) and an optional sub-path
// prefix, to check that the build works where a static host would put it.
//   node scripts/serve.mjs [--dir web/dist] [--port 8080] [--base /some/sub/path/]
// As a module: `const server = await serve({dir, port: 0, base})`, then server.url.
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json',
  '.map': 'application/json',
  '.wasm': 'application/wasm',
  '.webmanifest': 'application/manifest+json',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
  '.ico': 'image/x-icon',
  '.txt': 'text/plain; charset=utf-8',
  '.sqlite': 'application/vnd.sqlite3',
  '.ts': 'text/plain; charset=utf-8',
};

export function serve({ dir, port = 8080, host = '127.0.0.1', base = '/', quiet = true, types = {} } = {}) {
  const mime = { ...TYPES, ...types };
  const root = resolve(dir);
  const prefix = base.endsWith('/') ? base : `${base}/`;
  const server = createServer(async (req, res) => {
    const url = new URL(req.url, 'http://x');
    const log = (status) => quiet || console.log(`${status} ${req.method} ${url.pathname}`);
    if (!url.pathname.startsWith(prefix)) {
      res.writeHead(404).end('not found');
      return log(404);
    }
    let rel = decodeURIComponent(url.pathname.slice(prefix.length));
    let file = normalize(join(root, rel));
    if (file !== root && !file.startsWith(root + sep)) {
      res.writeHead(403).end('forbidden');
      return log(403);
    }
    try {
      if ((await stat(file)).isDirectory()) file = join(file, 'index.html');
      const body = await readFile(file);
      res.writeHead(200, {
        'content-type': mime[extname(file)] ?? 'application/octet-stream',
        'cache-control': file.endsWith('sw.js') || file.endsWith('.html') ? 'no-cache' : 'max-age=3600',
        'x-content-type-options': 'nosniff',
      });
      res.end(req.method === 'HEAD' ? undefined : body);
      log(200);
    } catch {
      res.writeHead(404, { 'content-type': 'text/plain' }).end('not found');
      log(404);
    }
  });
  return new Promise((resolvePromise, reject) => {
    server.once('error', reject);
    server.listen(port, host, () => {
      const { port: actual } = server.address();
      server.url = `http://${host}:${actual}${prefix}`;
      resolvePromise(server);
    });
  });
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const args = process.argv.slice(2);
  const opt = (name, fallback) => {
    const i = args.indexOf(`--${name}`);
    return i >= 0 ? args[i + 1] : fallback;
  };
  const here = fileURLToPath(new URL('..', import.meta.url));
  const server = await serve({
    dir: opt('dir', join(here, 'web/dist')),
    port: Number(opt('port', process.env.PORT ?? 8080)),
    base: opt('base', '/'),
    quiet: !args.includes('--verbose'),
  }).catch((err) => {
    console.error(`[fewimu] cannot serve: ${err.message}${err.code === 'EADDRINUSE' ? ' (set PORT=… to use another port)' : ''}`);
    process.exit(1);
  });
  console.log(`\n  fewimu is running at ${server.url}\n  (Ctrl+C stops it)\n`);
}
