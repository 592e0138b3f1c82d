//! Browser-only checks: the module runs on a page with a DOM, next to a canvas.
#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used)]

use wasm_bindgen::JsCast;
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn runs_in_a_page_and_uses_its_clock() {
    let window = web_sys::window().expect("a window");
    let document = window.document().expect("a document");
    let canvas: web_sys::HtmlCanvasElement = document
        .create_element("canvas")
        .unwrap()
        .dyn_into()
        .unwrap();
    canvas.set_width(64);
    assert_eq!(canvas.width(), 64);
    let performance = window.performance().expect("performance");
    let t0 = performance.now();
    let x: Vec<f32> = (0..200_000).map(|i| (i as f32 * 0.001).sin()).collect();
    let y = fewimu::moving_average(&x, 5).unwrap();
    assert_eq!(y.len(), x.len());
    assert!(performance.now() >= t0);
}
