//! `fewimu virtual-imu`: simulated IMU channels and foot contacts from a motion.

use crate::error::Error;
use crate::load::{load, LoadOptions, Loaded};
use fewimu_kinematics::{
    foot_contacts, left_right_partners, simulate, ContactParams, Foot, Gravity, Motion,
    VirtualSensor,
};
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::path::Path;

/// Parses `BONE` or `BONE:x,y,z` (offset in the joint frame, metres).
fn parse_sensor(motion: &Motion, spec: &str) -> Result<VirtualSensor, Error> {
    let (name, offset) = match spec.split_once(':') {
        Some((n, o)) => (n, Some(o)),
        None => (spec, None),
    };
    let joint = motion.skeleton.index_of(name).ok_or_else(|| {
        let names: Vec<&str> = motion
            .skeleton
            .joints()
            .iter()
            .map(|j| j.name.as_str())
            .collect();
        Error::Usage(format!(
            "--sensor {spec}: no joint '{name}'; the joints are {}",
            names.join(", ")
        ))
    })?;
    let mut s = VirtualSensor::at_joint(name, joint);
    if let Some(o) = offset {
        let v: Vec<f64> = o
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                Error::Usage(format!(
                    "--sensor {spec}: the offset must be x,y,z in metres"
                ))
            })?;
        let [x, y, z] = v[..] else {
            return Err(Error::Usage(format!(
                "--sensor {spec}: the offset must be three numbers x,y,z in metres"
            )));
        };
        s.offset_in_joint_m = Vector3::new(x, y, z);
    }
    Ok(s)
}

/// The feet of a skeleton: joints named like a foot, toe, ankle or heel, by side.
pub fn feet(motion: &Motion) -> Vec<Foot> {
    let s = &motion.skeleton;
    let partners = left_right_partners(s);
    let mut left = Vec::new();
    let mut right = Vec::new();
    for (j, joint) in s.joints().iter().enumerate() {
        let n = joint.name.to_ascii_lowercase();
        if !["foot", "toe", "ankle", "heel"]
            .iter()
            .any(|k| n.contains(k))
            || partners[j] == j
        {
            continue;
        }
        if n.contains("left") || n.starts_with('l') {
            left.push(j);
        } else if n.contains("right") || n.starts_with('r') {
            right.push(j);
        }
    }
    [("left", left), ("right", right)]
        .into_iter()
        .filter(|(_, j)| !j.is_empty())
        .map(|(name, joints)| Foot {
            name: name.into(),
            joints,
        })
        .collect()
}

/// Runs the command; returns a one-line report.
pub fn run(
    input: &Path,
    sensors: &[String],
    rate_hz: f64,
    output: &Path,
    opts: &LoadOptions,
) -> Result<String, Error> {
    let Loaded::Motion { motion, .. } = load(input, opts)? else {
        return Err(Error::Usage(format!(
            "{}: virtual-imu needs a skeletal motion (AMC with its ASF, or BVH)",
            input.display()
        )));
    };
    let kin = |source| Error::Kinematics {
        path: input.to_owned(),
        source,
    };
    let motion = if (motion.rate_hz - rate_hz).abs() > 1e-9 {
        fewimu_kinematics::resample(&motion, rate_hz).map_err(kin)?
    } else {
        motion
    };
    if sensors.is_empty() {
        return Err(Error::Usage(
            "give at least one --sensor BONE[:x,y,z]".into(),
        ));
    }
    let sensors: Vec<VirtualSensor> = sensors
        .iter()
        .map(|s| parse_sensor(&motion, s))
        .collect::<Result<_, _>>()?;
    let readings = simulate(&motion, &sensors, Gravity::default()).map_err(kin)?;
    let feet = feet(&motion);
    let contacts = foot_contacts(&motion, &feet, &ContactParams::default());
    let mut csv = String::from("time_s");
    for s in &sensors {
        for q in [
            "acc_x_mps2",
            "acc_y_mps2",
            "acc_z_mps2",
            "gyr_x_rads",
            "gyr_y_rads",
            "gyr_z_rads",
        ] {
            let _ = write!(csv, ",{}_{q}", s.name);
        }
    }
    for f in &feet {
        let _ = write!(csv, ",contact_{}", f.name);
    }
    csv.push('\n');
    for k in 0..motion.frames() {
        let _ = write!(csv, "{:.6}", k as f64 / motion.rate_hz);
        for r in &readings {
            for v in r.acc_sensor_mps2[3 * k..3 * k + 3]
                .iter()
                .chain(&r.gyr_sensor_rads[3 * k..3 * k + 3])
            {
                let _ = write!(csv, ",{v}");
            }
        }
        for i in 0..feet.len() {
            let _ = write!(csv, ",{}", u8::from(contacts.on_ground[k * feet.len() + i]));
        }
        csv.push('\n');
    }
    std::fs::write(output, csv.as_bytes()).map_err(|source| Error::Io {
        path: output.to_owned(),
        source,
    })?;
    let names: Vec<String> = feet
        .iter()
        .map(|f| format!("{} ({} joints)", f.name, f.joints.len()))
        .collect();
    Ok(format!(
        "{}: {} frames at {rate_hz} Hz, {} sensors, foot contacts for {} (ground at {:.3} m) → {}",
        input.display(),
        motion.frames(),
        sensors.len(),
        if names.is_empty() {
            "no feet found".to_owned()
        } else {
            names.join(", ")
        },
        contacts.ground_m,
        output.display()
    ))
}
