// Biometrics view: the names and number texts its panels share.

export const PLACEMENTS = { lb: 'lower back', lf: 'left foot', rf: 'right foot', waist: 'waist (belt, front)' };
export const FEATURE_SETS = { all: 'all 56 features', acc: 'acceleration (29)', gyr: 'angular velocity (29)', gait: 'gait features (21)', 'gait-step': 'gait, per step (12)', 'all+gait': 'the 56 and the gait features (77)' };
/** A percentage, or a dash. */
export const pct = (v, digits = 0) => (v === null || v === undefined || !Number.isFinite(v) ? '—' : `${v.toFixed(digits)} %`);
