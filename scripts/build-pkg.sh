#!/usr/bin/env bash
# Builds the `fewimu` npm package into pkg/ from crates/wasm (wasm-pack, release profile,
# wasm-opt from npm's binaryen), then adds the Node entry point and the package README.
# Usage: scripts/build-pkg.sh [--pack]   (--pack also writes pkg/../fewimu-X.Y.Z.tgz)
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$ROOT"
step "build:pkg: wasm-pack build crates/wasm → pkg/"
wasm-pack --quiet build crates/wasm --release --target web --out-dir ../../pkg --out-name fewimu 2>&1 \
  | grep -v 'failed to get wasm-pack version' || true
[ -f pkg/fewimu_bg.wasm ] || die "wasm-pack did not produce pkg/fewimu_bg.wasm"
node scripts/finish-pkg.mjs
if [ "${1:-}" = "--pack" ]; then
  (cd pkg && npm pack --pack-destination "$ROOT" --silent)
fi
