//! Decoded samples as CSV: one row per sample, the sensor's id first, SI units in the
//! column names, empty cells for fields a sample lacks. Values are written as the shortest
//! decimals that read back to the same `f32`, so a file written here and read back gives
//! the same samples (the CLI's `sensors decode --csv` and `sensors encode` meet here).

use crate::{Error, Result, Sample, SensorInfo};

/// The first line: a comment carrying the rate.
pub const MAGIC: &str = "# fewimu sensor samples";
/// The column header.
pub const COLUMNS: &str = "sensor,counter,time_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_rads,gyr_y_rads,gyr_z_rads,mag_x,mag_y,mag_z,quat_w,quat_x,quat_y,quat_z";

/// The CSV text of `samples`; `rate_hz` goes into the first line when known.
pub fn write(sensors: &[SensorInfo], samples: &[Sample], rate_hz: Option<f64>) -> String {
    use std::fmt::Write;
    let mut s = String::with_capacity(samples.len() * 120 + 200);
    match rate_hz {
        Some(r) => {
            let _ = writeln!(s, "{MAGIC} rate_hz={r}");
        }
        None => {
            let _ = writeln!(s, "{MAGIC}");
        }
    }
    s.push_str(COLUMNS);
    s.push('\n');
    fn cells<const N: usize>(s: &mut String, v: Option<[f32; N]>) {
        for k in 0..N {
            s.push(',');
            if let Some(v) = v {
                let _ = write!(s, "{}", v[k]);
            }
        }
    }
    for x in samples {
        let id = sensors
            .get(x.sensor as usize)
            .map_or("?", |i| i.id.as_str());
        s.push_str(id);
        s.push(',');
        if let Some(c) = x.counter {
            let _ = write!(s, "{c}");
        }
        s.push(',');
        if let Some(t) = x.time_s {
            let _ = write!(s, "{t}");
        }
        cells(&mut s, x.acc_mps2);
        cells(&mut s, x.gyr_rads);
        cells(&mut s, x.mag);
        cells(&mut s, x.quat);
        s.push('\n');
    }
    s
}

/// Whether `text` is such a file.
pub fn is_samples_csv(text: &str) -> bool {
    text.starts_with(MAGIC) || text.starts_with(COLUMNS)
}

/// Reads the CSV: the sensors in order of appearance, the samples, the rate if given.
pub fn read(text: &str) -> Result<(Vec<SensorInfo>, Vec<Sample>, Option<f64>)> {
    let mut rate = None;
    let mut sensors: Vec<SensorInfo> = Vec::new();
    let mut samples = Vec::new();
    let mut seen_columns = false;
    for (i, line) in text.lines().enumerate() {
        let no = i + 1;
        let bad = |reason: String| Error::Csv { line: no, reason };
        let line = line.trim_end_matches('\r');
        if line.is_empty() {
            continue;
        }
        if let Some(rest) = line.strip_prefix('#') {
            if let Some(r) = rest
                .split_ascii_whitespace()
                .find_map(|w| w.strip_prefix("rate_hz="))
            {
                rate = Some(
                    r.parse::<f64>()
                        .ok()
                        .filter(|r| r.is_finite() && *r > 0.0)
                        .ok_or_else(|| bad(format!("rate_hz={r} is not a positive rate")))?,
                );
            }
            continue;
        }
        if !seen_columns {
            if line != COLUMNS {
                return Err(bad(format!("the header must be {COLUMNS}")));
            }
            seen_columns = true;
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 16 {
            return Err(bad(format!("{} cells, not 16", f.len())));
        }
        let sensor = match sensors.iter().position(|s| s.id == f[0]) {
            Some(k) => k,
            None => {
                sensors.push(SensorInfo {
                    id: f[0].to_string(),
                    rate_hz: rate,
                    device: None,
                    mag_unit: "a.u.".into(),
                });
                sensors.len() - 1
            }
        };
        let num = |k: usize| -> Result<Option<f32>> {
            if f[k].is_empty() {
                return Ok(None);
            }
            f[k].parse::<f32>()
                .ok()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| {
                    bad(format!(
                        "column {} {:?} is not a finite number",
                        k + 1,
                        f[k]
                    ))
                })
        };
        fn group<const N: usize>(
            v: [Option<f32>; N],
            name: &str,
            no: usize,
        ) -> Result<Option<[f32; N]>> {
            match v.iter().filter(|x| x.is_some()).count() {
                0 => Ok(None),
                n if n == N => Ok(Some(v.map(|x| x.expect("counted")))),
                n => Err(Error::Csv {
                    line: no,
                    reason: format!("{name} has {n} of its {N} values"),
                }),
            }
        }
        let counter =
            if f[1].is_empty() {
                None
            } else {
                Some(f[1].parse::<u64>().map_err(|_| {
                    bad(format!("counter {:?} is not a non-negative integer", f[1]))
                })?)
            };
        let time_s = if f[2].is_empty() {
            None
        } else {
            Some(
                f[2].parse::<f64>()
                    .ok()
                    .filter(|t| t.is_finite())
                    .ok_or_else(|| bad(format!("time_s {:?} is not a number", f[2])))?,
            )
        };
        samples.push(Sample {
            sensor: sensor as u16,
            counter,
            time_s,
            acc_mps2: group([num(3)?, num(4)?, num(5)?], "acc", no)?,
            gyr_rads: group([num(6)?, num(7)?, num(8)?], "gyr", no)?,
            mag: group([num(9)?, num(10)?, num(11)?], "mag", no)?,
            quat: group([num(12)?, num(13)?, num(14)?, num(15)?], "quat", no)?,
        });
    }
    if !seen_columns {
        return Err(Error::Csv {
            line: text.lines().count().max(1),
            reason: format!("no header line {COLUMNS}"),
        });
    }
    Ok((sensors, samples, rate))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_errors() {
        let sensors = vec![
            SensorInfo {
                id: "lb".into(),
                ..SensorInfo::default()
            },
            SensorInfo {
                id: "rf".into(),
                ..SensorInfo::default()
            },
        ];
        let samples = vec![
            Sample {
                sensor: 1,
                counter: Some(3),
                acc_mps2: Some([0.1, 9.80665, -1e-7]),
                ..Sample::default()
            },
            Sample {
                sensor: 0,
                time_s: Some(0.125),
                quat: Some([1.0, 0.0, 0.0, 0.0]),
                gyr_rads: Some([f32::MIN_POSITIVE, 3.4e38, -0.3]),
                ..Sample::default()
            },
        ];
        let text = write(&sensors, &samples, Some(100.0));
        let (s, got, rate) = read(&text).unwrap();
        assert_eq!(rate, Some(100.0));
        assert_eq!(
            s.iter().map(|s| s.id.as_str()).collect::<Vec<_>>(),
            ["rf", "lb"]
        );
        assert_eq!(got[0].acc_mps2, samples[0].acc_mps2);
        assert_eq!(got[1].gyr_rads, samples[1].gyr_rads);
        assert_eq!(
            (got[0].sensor, got[1].sensor),
            (0, 1),
            "sensors in order of appearance"
        );
        let e = read(&text.replace("9.80665,", "9.80665x,")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 3: column 5 \"9.80665x\" is not a finite number"
        );
        let e = read(&text.replace("0.1,9.80665,", ",9.80665,")).unwrap_err();
        assert_eq!(e.to_string(), "line 3: acc has 2 of its 3 values");
    }
}
