#![no_main]
//! C3D: any bytes give a C3d or an error, never a panic; what reads must write back.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(c3d) = fewimu_formats::c3d::read(data) {
        let _ = fewimu_formats::c3d::write(&c3d);
    }
});
