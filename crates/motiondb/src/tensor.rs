//! Motion tensors (dissertation §2.1.6.2): the takes of several actors and motion classes,
//! time-normalised to a common length and stacked as actors × classes × repetitions ×
//! frames × DOFs, as used for multilinear motion models.

use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::frames::load_frames;

/// What to put in a tensor.
#[derive(Debug, Clone, PartialEq)]
pub struct TensorSpec {
    /// Actor names (`actors.name`), one tensor slice each.
    pub actors: Vec<String>,
    /// Keywords (motion classes or any keyword above them); a take belongs to a class when
    /// it is annotated with the keyword or one below it.
    pub classes: Vec<String>,
    /// Takes per actor and class, the lowest motion ids first.
    pub repetitions: usize,
    /// Frames every take is resampled to (linear interpolation in time).
    pub frames: usize,
    /// Only takes of this collection (`motion.source`), if given.
    pub source: Option<String>,
}

/// The tensor: `data` is row-major over `shape` = [actors, classes, repetitions, frames,
/// DOFs]; a slot without a take is NaN and its `motions` entry `None`.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionTensor {
    /// [actors, classes, repetitions, frames, dofs].
    pub shape: [usize; 5],
    /// The DOF names (`<joint>.<channel>`), shared by every take.
    pub channels: Vec<String>,
    /// The values (AMC file units: the skeleton's length unit, degrees).
    pub data: Vec<f32>,
    /// Per actor × class × repetition: the motion id that filled it.
    pub motions: Vec<Option<i64>>,
}

const TAKES: &str = "WITH RECURSIVE under (id, depth) AS ( \
    SELECT id, 0 FROM keywords WHERE keyword = ?1 \
    UNION ALL SELECT k.id, u.depth + 1 FROM keywords k JOIN under u ON k.parent_id = u.id WHERE u.depth < 64) \
    SELECT DISTINCT f.id, m.id FROM motion m \
    JOIN annotations an ON an.motion_id = m.id JOIN under u ON u.id = an.keyword_id \
    JOIN actors_motion am ON am.motion_id = m.id JOIN actors a ON a.id = am.actors_id \
    JOIN amc_file f ON f.motion_id = m.id \
    WHERE a.name = ?2 AND (?3 IS NULL OR m.source = ?3) ORDER BY m.id, f.id LIMIT ?4";

/// Linear-interpolation resampling of `frames_in` frames × `n` channels to `frames_out`.
pub fn time_normalise(data: &[f32], n: usize, frames_in: usize, frames_out: usize) -> Vec<f32> {
    let mut out = vec![f32::NAN; frames_out * n];
    if frames_in == 0 || n == 0 {
        return out;
    }
    for f in 0..frames_out {
        let t = if frames_out > 1 {
            f as f64 * (frames_in - 1) as f64 / (frames_out - 1) as f64
        } else {
            0.0
        };
        let i = (t.floor() as usize).min(frames_in - 1);
        let j = (i + 1).min(frames_in - 1);
        let w = (t - i as f64) as f32;
        for c in 0..n {
            let a = data[i * n + c];
            let b = data[j * n + c];
            out[f * n + c] = a + (b - a) * w;
        }
    }
    out
}

/// Builds the tensor of `spec` from the AMC takes' frame blobs.
pub fn motion_tensor<E: Engine + ?Sized>(
    engine: &mut E,
    spec: &TensorSpec,
) -> Result<MotionTensor> {
    if spec.actors.is_empty() || spec.classes.is_empty() || spec.repetitions == 0 || spec.frames < 2
    {
        return Err(Error::Query(
            "motion tensor: give at least one actor and one class, repetitions ≥ 1 and frames ≥ 2"
                .into(),
        ));
    }
    let (na, nc, nr, nf) = (
        spec.actors.len(),
        spec.classes.len(),
        spec.repetitions,
        spec.frames,
    );
    let mut channels: Option<Vec<String>> = None;
    let mut slots: Vec<Option<(i64, Vec<f32>)>> = Vec::with_capacity(na * nc * nr);
    for actor in &spec.actors {
        for class in &spec.classes {
            let rows = engine.query(
                TAKES,
                &[
                    class.as_str().into(),
                    actor.as_str().into(),
                    spec.source
                        .as_deref()
                        .map_or(crate::Value::Null, crate::Value::from),
                    (nr as i64).into(),
                ],
            )?;
            for r in 0..nr {
                if r >= rows.len() {
                    slots.push(None);
                    continue;
                }
                let file_id: i64 = rows.get(r, 0)?;
                let motion_id: i64 = rows.get(r, 1)?;
                let f = load_frames(engine, "amc_file", file_id)?;
                match &channels {
                    None => channels = Some(f.channels.clone()),
                    Some(c) if *c != f.channels => {
                        return Err(Error::Query(format!(
                            "motion tensor: take {motion_id} ({actor}, {class}) has other DOFs than the first take; \
                             a tensor needs one skeleton layout"
                        )))
                    }
                    Some(_) => {}
                }
                let n = f.channels.len();
                slots.push(Some((
                    motion_id,
                    time_normalise(&f.data, n, f.frame_count, nf),
                )));
            }
        }
    }
    let channels = channels.ok_or_else(|| {
        Error::Query("motion tensor: no AMC take matches any actor and class given".into())
    })?;
    let nd = channels.len();
    let mut data = Vec::with_capacity(na * nc * nr * nf * nd);
    let mut motions = Vec::with_capacity(slots.len());
    for s in slots {
        match s {
            Some((m, d)) => {
                data.extend_from_slice(&d);
                motions.push(Some(m));
            }
            None => {
                data.extend(std::iter::repeat_n(f32::NAN, nf * nd));
                motions.push(None);
            }
        }
    }
    Ok(MotionTensor {
        shape: [na, nc, nr, nf, nd],
        channels,
        data,
        motions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_normalise_is_exact_on_lines() {
        // Two channels: 2t and 5 − t over 5 frames, to 9 frames.
        let data: Vec<f32> = (0..5)
            .flat_map(|t| [2.0 * t as f32, 5.0 - t as f32])
            .collect();
        let out = time_normalise(&data, 2, 5, 9);
        for f in 0..9 {
            let t = f as f32 * 4.0 / 8.0;
            assert!((out[2 * f] - 2.0 * t).abs() < 1e-6);
            assert!((out[2 * f + 1] - (5.0 - t)).abs() < 1e-6);
        }
        assert_eq!(out[0], 0.0);
        assert_eq!(out[16], 8.0);
    }
}
