// fewimu service worker (generated at build time by web/vite.config.js from this file).
// Precaches every file of the build under a versioned cache; serves them cache-first so
// the app starts and works with the network off; deletes older versions on activate.
const VERSION = '__FEWIMU_VERSION__';
const CACHE = `fewimu-static-${VERSION}`;
const ASSETS = ['__FEWIMU_ASSETS__'];

self.addEventListener('install', (event) => {
  event.waitUntil(
    caches
      .open(CACHE)
      .then((cache) => cache.addAll(ASSETS.map((a) => new URL(a, self.registration.scope))))
      .then(() => self.skipWaiting()),
  );
});

self.addEventListener('activate', (event) => {
  event.waitUntil(
    caches
      .keys()
      .then((keys) => Promise.all(keys.filter((k) => k.startsWith('fewimu-static-') && k !== CACHE).map((k) => caches.delete(k))))
      .then(() => self.clients.claim()),
  );
});

self.addEventListener('message', (event) => {
  if (event.data === 'version') event.source?.postMessage({ type: 'version', version: VERSION, cache: CACHE });
});

self.addEventListener('fetch', (event) => {
  const request = event.request;
  if (request.method !== 'GET' || new URL(request.url).origin !== self.location.origin) return;
  event.respondWith(
    (async () => {
      const cache = await caches.open(CACHE);
      const hit = await cache.match(request, { ignoreSearch: request.mode === 'navigate' });
      if (hit) return hit;
      try {
        return await fetch(request);
      } catch (err) {
        // Offline and not precached: a navigation still gets the app shell.
        if (request.mode === 'navigate') {
          const shell = await cache.match(new URL('./', self.registration.scope));
          if (shell) return shell;
        }
        throw err;
      }
    })(),
  );
});
