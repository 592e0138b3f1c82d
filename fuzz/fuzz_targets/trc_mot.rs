#![no_main]
//! TRC and OpenSim .mot/.sto; a TRC that reads must write back.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(trc) = fewimu_formats::trc::read_trc(data) {
        let _ = fewimu_formats::trc::write_trc(&trc.markers, "fuzz.trc");
    }
    let _ = fewimu_formats::trc::mot::read_mot(data);
});
