#![no_main]
//! ASF/AMC: the input is split at the first `:FULLY-SPECIFIED` (or taken whole as an
//! ASF); the ASF part is parsed, then the rest as an AMC of that skeleton. A small fixed
//! skeleton also parses every input as an AMC.
use libfuzzer_sys::fuzz_target;

const ASF: &str = ":version 1.10
:name fuzz
:units
  mass 1.0
  length 0.45
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name lfemur
     direction 0 -1 0
     length 7
     axis 0 0 20 XYZ
    dof rx ry rz
    limits (-160.0 20.0)
           (-70.0 70.0)
           (-60.0 70.0)
  end
  begin
     id 2
     name ltibia
     direction 0 -1 0
     length 7
     axis 0 0 20 XYZ
    dof rx
    limits (-10.0 170.0)
  end
:hierarchy
  begin
    root lfemur
    lfemur ltibia
  end
";

fuzz_target!(|data: &[u8]| {
    let split = data.windows(16).position(|w| w == b":FULLY-SPECIFIED").unwrap_or(data.len());
    let (asf, amc) = data.split_at(split);
    if let Ok(asf) = fewimu_formats::asf_amc::read_asf(asf) {
        let _ = fewimu_formats::asf_amc::read_amc(&asf, amc);
    }
    if let Ok(fixed) = fewimu_formats::asf_amc::read_asf(ASF.as_bytes()) {
        let _ = fewimu_formats::asf_amc::read_amc(&fixed, data);
    }
});
