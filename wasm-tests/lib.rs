//! Test-only crate: see `tests/`. The suites call the exports of the `fewimu` wasm crate
//! compiled to wasm32 and run under Node (`wasm-bindgen-test-runner`) and in headless
//! Chromium (`WASM_BINDGEN_USE_BROWSER=1`), see `scripts/test.sh`.
