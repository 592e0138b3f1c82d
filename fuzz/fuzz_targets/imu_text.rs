#![no_main]
//! IMU text exports: detection, the readers that need no mapping, the Mobilise-D CSV
//! reader on any input, and the CSV writer on whatever reads.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = fewimu_formats::imu_text::detect(data);
    if let Ok(rec) = fewimu_formats::imu_text::read(data) {
        let _ = fewimu_formats::csv_export::write_imu_csv(&rec);
    }
    let _ = fewimu_formats::imu_text::read_mobilised_csv(data);
    let _ = fewimu_formats::imu_text::read_geneactiv(data);
    let _ = fewimu_formats::imu_text::read_xsens(data);
});
