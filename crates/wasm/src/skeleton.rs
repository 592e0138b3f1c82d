use crate::js_error;
use fewimu_kinematics::{demo, Skeleton};
use wasm_bindgen::prelude::*;

/// A skeleton as the viewer takes it: joint names and parent indices (`-1` for a root).
#[wasm_bindgen(js_name = Skeleton)]
pub struct JsSkeleton(pub(crate) Skeleton);

#[wasm_bindgen(js_class = Skeleton)]
impl JsSkeleton {
    /// Number of joints.
    #[wasm_bindgen(getter, js_name = jointCount)]
    pub fn joint_count(&self) -> usize {
        self.0.len()
    }

    /// Joint names, parents first.
    #[wasm_bindgen(getter)]
    pub fn names(&self) -> Vec<String> {
        self.0.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// Parent index per joint, `-1` for a root.
    #[wasm_bindgen(getter)]
    pub fn parents(&self) -> Vec<i32> {
        self.0.parent_indices()
    }
}

/// The built-in 21-joint demo skeleton (y up, facing +z, metres).
#[wasm_bindgen(js_name = demoSkeleton)]
pub fn demo_skeleton() -> JsSkeleton {
    JsSkeleton(demo::skeleton())
}

/// `frames` frames of the built-in walk at `rateHz`, computed by forward kinematics:
/// global joint positions, `frames × joints × 3`, metres.
#[wasm_bindgen(js_name = demoWalk)]
pub fn demo_walk(
    frames: usize,
    #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
) -> Result<Vec<f32>, JsError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(js_error(
            "demoWalk",
            format!("rateHz must be a finite rate > 0 Hz, got {rate_hz}"),
        ));
    }
    const MAX_FRAMES: usize = 1 << 20;
    if frames > MAX_FRAMES {
        return Err(js_error(
            "demoWalk",
            format!("{frames} frames is more than the {MAX_FRAMES} allowed"),
        ));
    }
    demo::walk_positions(frames, rate_hz).map_err(|e| js_error("demoWalk", e))
}
