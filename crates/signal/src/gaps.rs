use crate::{check_frames_with_gaps, Error, Result};

/// Fills NaN samples of each channel of frames × channels row-major data by linear
/// interpolation between the nearest valid samples; before the first and after the last
/// valid sample the nearest valid value is held. Returns how many values were filled, so
/// a caller can report it (a gap is data the sensor did not deliver, never to be hidden).
///
/// Infinite values are an error (they are corrupt data, not gaps), and so is a channel
/// with no valid sample at all.
pub fn interpolate_gaps(data: &mut [f32], channels: usize) -> Result<usize> {
    let frames = check_frames_with_gaps(data, channels)?;
    let mut filled = 0;
    for c in 0..channels {
        let at = |f: usize| f * channels + c;
        let Some(first) = (0..frames).find(|&f| !data[at(f)].is_nan()) else {
            if frames == 0 {
                continue;
            }
            return Err(Error::NonFinite {
                frame: 0,
                channel: c,
                value: f32::NAN,
            });
        };
        for f in 0..first {
            data[at(f)] = data[at(first)];
            filled += 1;
        }
        let mut last = first;
        for f in first + 1..frames {
            if data[at(f)].is_nan() {
                continue;
            }
            if f > last + 1 {
                let (a, b) = (f64::from(data[at(last)]), f64::from(data[at(f)]));
                for g in last + 1..f {
                    let t = (g - last) as f64 / (f - last) as f64;
                    data[at(g)] = (a + (b - a) * t) as f32;
                    filled += 1;
                }
            }
            last = f;
        }
        for f in last + 1..frames {
            data[at(f)] = data[at(last)];
            filled += 1;
        }
    }
    Ok(filled)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fills_inner_gaps_linearly_and_holds_the_ends() {
        let n = f32::NAN;
        let mut d = vec![n, 10.0, 1.0, 20.0, n, n, n, n, 4.0, 50.0, n, 60.0];
        // channel 0: NaN 1 NaN NaN 4 NaN → 1 1 2 3 4 4; channel 1: 10 20 NaN NaN 50 60
        let filled = interpolate_gaps(&mut d, 2).unwrap();
        assert_eq!(
            d,
            vec![1.0, 10.0, 1.0, 20.0, 2.0, 30.0, 3.0, 40.0, 4.0, 50.0, 4.0, 60.0]
        );
        assert_eq!(filled, 6);
        let mut clean = vec![1.0, 2.0, 3.0];
        assert_eq!(interpolate_gaps(&mut clean, 1), Ok(0));
    }

    #[test]
    fn rejects_empty_channels_and_infinities() {
        let mut d = vec![1.0, f32::NAN, 2.0, f32::NAN];
        assert!(matches!(
            interpolate_gaps(&mut d, 2),
            Err(Error::NonFinite { channel: 1, .. })
        ));
        let mut d = vec![1.0, f32::INFINITY];
        assert!(matches!(
            interpolate_gaps(&mut d, 1),
            Err(Error::NonFinite { frame: 1, .. })
        ));
        assert_eq!(
            interpolate_gaps(&mut [1.0, 2.0, 3.0], 2),
            Err(Error::PartialFrame {
                len: 3,
                channels: 2
            })
        );
    }
}
