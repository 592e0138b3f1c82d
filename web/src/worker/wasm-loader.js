// Compiles a .wasm file, streaming when the host serves it as application/wasm and from
// the whole response otherwise (many static hosts use application/octet-stream), without
// logging an error either way.

/** @param {string | URL} url */
export async function compileWasm(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status} ${response.statusText}`);
  const type = response.headers.get('content-type') ?? '';
  if (WebAssembly.compileStreaming && type.split(';')[0].trim() === 'application/wasm') {
    return WebAssembly.compileStreaming(response);
  }
  return WebAssembly.compile(await response.arrayBuffer());
}
