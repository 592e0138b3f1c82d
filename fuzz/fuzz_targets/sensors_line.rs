#![no_main]
//! The line-protocol decoder on any bytes, in chunks whose sizes come from the input,
//! checked against the same bytes in one chunk (split invariance) and for its counts after
//! every push. The first byte's low bits give the number of chunk sizes that follow; its
//! high bits may put a valid header (CSV with checksums, NDJSON, CSV in g and deg/s with a
//! wrapping counter) in front of the rest, so that the fuzzer reaches the sample parsers,
//! and repeat the rest past twice the line limit, so that it meets overlong lines.
use fewimu_sensors::line::LineDecoder;
use fewimu_sensors::Decoder;
use libfuzzer_sys::fuzz_target;

#[path = "sensors_common.rs"]
mod common;

const HEADERS: [&str; 4] = [
    "",
    "#fewimu-line 1 rate_hz=100 format=csv sensors=a,b,c channels=counter,time_s,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z,mag_x,mag_y,mag_z,quat_w,quat_x,quat_y,quat_z checksum=xor\n",
    "#fewimu-line 1 rate_hz=50 format=ndjson sensors=a,b checksum=none\n",
    "#fewimu-line 1 rate_hz=200 format=csv sensors=x channels=counter,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z acc_unit=g gyr_unit=deg/s counter_mod=1000\n",
];

fn make() -> Box<dyn Decoder> {
    Box::new(LineDecoder::new())
}

fuzz_target!(|data: &[u8]| {
    let (mode, sizes, rest) = common::split(data);
    let mut bytes = HEADERS[mode as usize % 4].as_bytes().to_vec();
    bytes.extend_from_slice(rest);
    if mode & 4 != 0 && !rest.is_empty() {
        // The rest repeated past the line limit: long lines, split anywhere.
        while bytes.len() < 2 * fewimu_sensors::line::MAX_LINE {
            bytes.extend_from_slice(rest);
        }
        bytes.push(b'\n');
    }
    common::split_invariant(make, &bytes, sizes);
});
