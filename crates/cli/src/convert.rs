//! `fewimu convert IN OUT`: between the formats that have writers.

use crate::error::Error;
use crate::load::{load, markers, LoadOptions, Loaded};
use fewimu_formats::{bvh, c3d, csv_export, trc};
use std::path::Path;

/// Converts `input` to `output`, the format chosen by the output's extension:
/// `.bvh` (from AMC or BVH), `.c3d` / `.trc` (from C3D or TRC markers), `.csv` (joint
/// positions of a motion, marker positions, or IMU channels).
pub fn run(input: &Path, output: &Path, opts: &LoadOptions) -> Result<String, Error> {
    let loaded = load(input, opts)?;
    let ext = output
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let fail = |source| Error::Format {
        path: output.to_owned(),
        source,
    };
    let name = output
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("out.trc");
    let bytes: Vec<u8> = match (ext.as_str(), &loaded, markers(&loaded)) {
        ("bvh", Loaded::Motion { motion, .. }, _) => bvh::write(motion, &bvh::WriteOptions::default()).map_err(fail)?.into_bytes(),
        ("c3d", Loaded::C3d(c), _) => c3d::write(c).map_err(fail)?,
        ("c3d", _, Some(m)) => c3d::write(&c3d::C3d::new(m.clone())).map_err(fail)?,
        ("trc", _, Some(m)) => trc::write_trc(m, name).map_err(fail)?,
        ("csv", Loaded::Motion { motion, .. }, _) => csv_export::write_joint_positions_csv(motion).map_err(fail)?,
        ("csv", Loaded::Imu(_, rec), _) => csv_export::write_imu_csv(rec).map_err(fail)?,
        ("csv", _, Some(m)) => csv_export::write_marker_csv(m).map_err(fail)?,
        (ext, _, _) => {
            return Err(Error::Usage(format!(
                "cannot convert {} to '.{ext}': writers exist for .bvh (from AMC/BVH), .c3d and .trc (from C3D/TRC markers) and .csv (motion joint positions, markers, IMU channels)",
                input.display()
            )))
        }
    };
    std::fs::write(output, &bytes).map_err(|source| Error::Io {
        path: output.to_owned(),
        source,
    })?;
    Ok(format!(
        "{} → {} ({} bytes)",
        input.display(),
        output.display(),
        bytes.len()
    ))
}
