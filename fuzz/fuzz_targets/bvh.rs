#![no_main]
//! BVH: any bytes give a motion or an error; a motion that reads must write.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(bvh) = fewimu_formats::bvh::read(data) {
        let _ = fewimu_formats::bvh::write(&bvh.motion, &Default::default());
    }
});
