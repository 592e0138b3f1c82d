#!/usr/bin/env python3
"""Baseline: Mobilise-D reference initial-contact (IC) detectors (mobgap 1.2.0) on real data.

This is a benchmark baseline for the project's lower-back contact detection. It is not part of
the product and is not run in CI.

Install (once, outside the repo):

    python3 -m venv /work/venv-mobgap && /work/venv-mobgap/bin/pip install mobgap==1.2.0

Run (from the repo root):

    /work/venv-mobgap/bin/python scripts/bench/contacts_mobgap.py --dataset voisard
    /work/venv-mobgap/bin/python scripts/bench/contacts_mobgap.py --dataset mobgap --json
    /work/venv-mobgap/bin/python scripts/bench/contacts_mobgap.py --dataset voisard --ours ours.json

    --data DIR   the data folder (default: $FEWIMU_DATA, else ../shared/data relative to the repo root)
    --json       print one JSON object instead of a table
    --context bout|whole  run the detectors once per walking bout (default, mobgap's convention) or
                 once on the whole recording with detections filtered to the bouts (as fewimu's eval)
    --ours FILE  a JSON object with the same metric keys (`fewimu contacts eval --json`), printed as an
                 extra row (and under "ours" in the JSON output)

What it runs: IC detectors IcdIonescu, IcdShinImproved, IcdHKLeeImproved, each followed by the
laterality classifiers LrcUllrich (pretrained default model) and LrcMcCamley, all with default
parameters, at 100 Hz, once per evaluation region (= walking bout), on body-frame data
(acc_is/ml/pa in m/s^2 with x = "is" vertical, gyr in deg/s).

Datasets (see the data README sections 1 and 2):
  voisard  voisard2023_ipol_gait_imu, subjects 1-10, trials 1-2, lower-back sensor. The timeline is
           rebuilt on PacketCounter (missing packets NaN, then linear interpolation). The tilted
           sensor is rotated by the smallest rotation taking the mean acceleration of the first 1 s
           (standing) to +x, then y and z are negated (Xsens x up/y left/z back -> Mobilise-D x up/
           y right/z forward, needed by the laterality classifiers). Reference IC = end of each swing interval of a foot that lies entirely
           inside TrialBoundaries. One evaluation region = TrialBoundaries. Reference system name:
           "foot_sensors".
  mobgap   mobgap_tvs_lab_example HA_001 and MS_001 (3 trials each). Level MicroWB. Reference
           systems INDIP and Stereophoto are scored separately; regions = that system's MicroWBs;
           reference ICs with a missing time are dropped.

Metrics (the same definitions as the project's Rust evaluator):
  * detected ICs outside every evaluation region are ignored;
  * matching at tolerance tol (0.5 s and 0.1 s), per trial: all (detected, reference) pairs with
    |dt| <= tol, sorted by |dt| (ties: earlier reference, then earlier detection), accepted
    greedily when neither member is matched yet; the foot is not used for matching;
  * ic_precision = TP/detected, ic_recall = TP/reference, F1 = 2PR/(P+R) (0 when undefined), at
    0.5 s (`ic_precision`, `ic_recall`, `ic_f1_500ms`) and 0.1 s (`ic_precision_100ms`,
    `ic_recall_100ms`, `ic_f1_100ms`);
  * median_timing_error_s = median |dt| over the matches at 0.5 s;
  * steps_detected_pct = 100 * matched reference ICs at 0.5 s / reference ICs;
  * lr_classified_pct = 100 * matches at 0.5 s whose detected foot equals the reference foot /
    matches at 0.5 s;
  * dataset figures are POOLED over trials (sums of counts, median over all matches);
  * samples_per_s = samples of 100 Hz input processed / wall time of the IC detector's detect()
    calls (lr_samples_per_s: the same for the laterality classifier's predict() calls). One
    untimed warm-up call per algorithm is made first; each call is timed
    --repeat times (default 5) and its fastest time is summed, so that other load on the machine
    does not distort the figure. Each call costs a few ms whatever its length, so short bouts give
    lower figures.
Undefined ratios (no detections, no references, no matches) are 0 for P/R/F1 and null otherwise.
"""

import argparse
import json
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from mobgap.consts import GRAV_MS2
from mobgap.initial_contacts import IcdHKLeeImproved, IcdIonescu, IcdShinImproved
from mobgap.laterality import LrcMcCamley, LrcUllrich
from mobgap.utils.conversions import to_body_frame

FS = 100.0
TOLS = {"500ms": 0.5, "100ms": 0.1}
SENSOR_COLS = ["acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z"]
AXIS_SIGNS_XSENS_TO_MOBILISED = np.array([1.0, -1.0, -1.0])  # see load_voisard
IC_DETECTORS = {"IcdIonescu": IcdIonescu, "IcdShinImproved": IcdShinImproved, "IcdHKLeeImproved": IcdHKLeeImproved}
LR_CLASSIFIERS = {"LrcUllrich": LrcUllrich, "LrcMcCamley": LrcMcCamley}
METRIC_KEYS = [
    "ic_precision", "ic_recall", "ic_f1_500ms",
    "ic_precision_100ms", "ic_recall_100ms", "ic_f1_100ms",
    "median_timing_error_s", "steps_detected_pct", "lr_classified_pct",
]  # fmt: skip


# ----------------------------------------------------------------------------- data loading
# A trial is a dict: name, reference_system, imu (body-frame DataFrame on a 100 Hz timeline, sample i
# at time i/100 s), regions [(start, end)] (inclusive sample indices), ref (list of (time_s, foot)).


def rotation_to_x(g):
    """Smallest rotation matrix R with R @ (g/|g|) = +x (Rodrigues)."""
    a = g / np.linalg.norm(g)
    b = np.array([1.0, 0.0, 0.0])
    v = np.cross(a, b)
    s, c = np.linalg.norm(v), float(a @ b)
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        return np.diag([-1.0, 1.0, -1.0])  # 180 deg about y
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k * ((1 - c) / s**2)


def load_voisard(data_dir):
    root = Path(data_dir) / "voisard2023_ipol_gait_imu" / "GaitData"
    trials = []
    for s in range(1, 11):
        for t in (1, 2):
            name = f"{s}-{t}"
            raw = pd.read_csv(root / f"{name}_lb.txt", sep="\t", skiprows=1)
            counter = raw["PacketCounter"].to_numpy().astype(np.int64)
            if np.any(np.diff(counter) <= 0):
                raise ValueError(f"{name}: PacketCounter is not strictly increasing")
            idx = counter - counter[0]
            n = int(idx[-1]) + 1
            # Timeline on the counter: missing packets are NaN rows, then linear interpolation.
            timeline = np.full((n, 6), np.nan)
            timeline[idx] = raw[["Acc_X", "Acc_Y", "Acc_Z", "Gyr_X", "Gyr_Y", "Gyr_Z"]].to_numpy(float)
            timeline = pd.DataFrame(timeline).interpolate(method="linear", limit_direction="both").to_numpy()
            acc = timeline[:, :3]  # m/s^2
            gyr = np.rad2deg(timeline[:, 3:])  # rad/s -> deg/s
            # Gravity direction: mean acceleration over the first 1 s (standing still).
            g = acc[: int(FS)].mean(axis=0)
            g_norm = float(np.linalg.norm(g))
            if abs(g_norm - GRAV_MS2) > 0.5:
                warnings.warn(f"{name}: |mean acc over first 1 s| = {g_norm:.3f} m/s^2, not ~9.81", stacklevel=1)
            rot = rotation_to_x(g)
            acc, gyr = acc @ rot.T, gyr @ rot.T
            # After that rotation the frame is x up, y left, z backward (the MTw's z axis is the normal of
            # its case, pointing out of the back; gravity has a +z part because L5/the sacrum faces
            # backward-upward). Mobilise-D's sensor frame is x up, y right, z forward, so negate y and z
            # (a 180 deg rotation about x; still right-handed). Without this the laterality classifiers
            # are worse than chance (LrcUllrich 34 % correct instead of 88 %); the IC detectors do not
            # depend on it (IcdIonescu uses acc_is, the other two the norm).
            acc, gyr = acc * AXIS_SIGNS_XSENS_TO_MOBILISED, gyr * AXIS_SIGNS_XSENS_TO_MOBILISED
            imu = to_body_frame(pd.DataFrame(np.hstack([acc, gyr]), columns=SENSOR_COLS))

            labels = json.loads((root / f"{name}.json").read_text().replace("NaN", "null"))
            tb0, tb1 = (int(v) for v in labels["TrialBoundaries"])
            ref = []
            for key, foot in (("LeftFootEvents", "left"), ("RightFootEvents", "right")):
                for start, end in labels[key]:
                    if start >= tb0 and end <= tb1:  # swing interval entirely inside the trial
                        ref.append((end / FS, foot))  # IC = end of swing (FC = start, unused here)
            ref.sort()
            trials.append(
                dict(
                    name=name,
                    reference_system="foot_sensors",
                    imu=imu,
                    regions=[(tb0, tb1)],
                    ref=ref,
                    info=dict(gravity_norm=g_norm, missing_packets=n - len(counter)),
                )
            )
    return trials


def load_mobgap(data_dir):
    root = Path(data_dir) / "mobgap_tvs_lab_example"
    trials = []
    for subject in ("HA_001", "MS_001"):
        for imu_file in sorted((root / subject / "derived_csv").glob("*_lowerback_imu.csv")):
            trial = imu_file.name.removesuffix("_lowerback_imu.csv")
            raw = pd.read_csv(imu_file)
            if not np.allclose(raw["time_s"].to_numpy(), raw["sample"].to_numpy() / FS):
                raise ValueError(f"{imu_file}: time_s is not sample/100")
            sensor = pd.DataFrame(
                {
                    **{f"acc_{a}": raw[f"acc_{a}_g"] * GRAV_MS2 for a in "xyz"},  # g -> m/s^2
                    **{f"gyr_{a}": raw[f"gyr_{a}_dps"] for a in "xyz"},  # already deg/s
                }
            )
            imu = to_body_frame(sensor)  # x is already vertical: x->is, y->ml, z->pa
            events = pd.read_csv(imu_file.with_name(f"{trial}_reference_events.csv"))
            events = events[events["level"] == "MicroWB"]
            for system in ("INDIP", "Stereophoto"):
                ev = events[events["system"] == system]
                if ev.empty:
                    continue  # this trial has no reference from that system
                wbs = ev.groupby("wb_index")[["wb_start_s", "wb_end_s"]].first().sort_values("wb_start_s")
                regions = [(round(a * FS), min(round(b * FS), len(imu) - 1)) for a, b in wbs.to_numpy()]
                for (_, e0), (s1, _) in zip(regions, regions[1:]):
                    if s1 <= e0:
                        raise ValueError(f"{subject}/{trial}/{system}: overlapping MicroWBs")
                ic = ev[ev["event"] == "IC"]
                n_nan = int(ic["time_s"].isna().sum())
                ic = ic.dropna(subset=["time_s"])
                ref = sorted((float(t), str(f).lower()) for t, f in zip(ic["time_s"], ic["foot"]))
                trials.append(
                    dict(
                        name=f"{subject}/{trial}",
                        reference_system=system,
                        imu=imu,
                        regions=regions,
                        ref=ref,
                        info=dict(dropped_nan_ics=n_nan),
                    )
                )
    return trials


# ----------------------------------------------------------------------------- matching and metrics


def match(det_t, ref_t, tol):
    """Greedy one-to-one matching. Returns [(det_index, ref_index, |dt|)].

    Pairs with |dt| <= tol sorted by |dt|, then reference time, then detection time; a pair is
    accepted when neither member is matched yet. |dt| is rounded to 1e-9 s so that float noise
    (e.g. 5.13 - 5.03 vs 0.1) neither breaks ties nor the tolerance.
    """
    pairs = []
    for i, d in enumerate(det_t):
        for j, r in enumerate(ref_t):
            dt = round(abs(d - r), 9)
            if dt <= tol:
                pairs.append((dt, r, d, i, j))
    pairs.sort()
    used_d, used_r, out = set(), set(), []
    for dt, _, _, i, j in pairs:
        if i not in used_d and j not in used_r:
            used_d.add(i)
            used_r.add(j)
            out.append((i, j, dt))
    return out


def ratio(num, den):
    return num / den if den else 0.0


def f1(p, r):
    return 2 * p * r / (p + r) if p + r > 0 else 0.0


def score_counts(det, ref):
    """det: [(time_s, foot)] inside the regions; ref: [(time_s, foot)]. Returns raw counts + matches."""
    det_t, ref_t = [d[0] for d in det], [r[0] for r in ref]
    c = {"n_detected": len(det), "n_reference": len(ref)}
    for key, tol in TOLS.items():
        c[f"tp_{key}"] = len(match(det_t, ref_t, tol))
    m = match(det_t, ref_t, TOLS["500ms"])
    c["abs_errors_s"] = [dt for _, _, dt in m]
    c["n_lr_correct"] = sum(det[i][1] == ref[j][1] for i, j, _ in m)
    c["matches_500ms"] = m
    return c


def metrics_from_counts(c):
    nd, nr = c["n_detected"], c["n_reference"]
    out = {}
    for key, suffix in (("500ms", ""), ("100ms", "_100ms")):
        p, r = ratio(c[f"tp_{key}"], nd), ratio(c[f"tp_{key}"], nr)
        out[f"ic_precision{suffix}"], out[f"ic_recall{suffix}"], out[f"ic_f1_{key}"] = p, r, f1(p, r)
    errs, tp = c["abs_errors_s"], c["tp_500ms"]
    out["median_timing_error_s"] = float(np.median(errs)) if errs else None
    out["steps_detected_pct"] = 100.0 * tp / nr if nr else None
    out["lr_classified_pct"] = 100.0 * c["n_lr_correct"] / tp if tp else None
    out.update({k: c[k] for k in ("n_detected", "n_reference", "tp_500ms", "tp_100ms", "n_lr_correct")})
    return out


# ----------------------------------------------------------------------------- running mobgap


def timed(fn, repeat):
    """(result, fastest wall time of `repeat` calls): the minimum is robust to other load on the machine."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return result, best


def run_region(icd_cls, lrc_classes, imu, start, end, timers, repeat=1):
    """Run one IC detector and all LR classifiers on imu[start:end+1]. Returns {lrc: [(time_s, foot)]}."""
    data = imu.iloc[start : end + 1].reset_index(drop=True)
    ic_list, dt = timed(lambda: icd_cls().detect(data, sampling_rate_hz=FS).ic_list_, repeat)
    timers["icd_s"] += dt
    timers["samples"] += len(data)
    out = {}
    for lrc_name, lrc_cls in lrc_classes.items():
        lr, dt = timed(lambda: lrc_cls().predict(data, ic_list, sampling_rate_hz=FS).ic_lr_list_, repeat)
        timers[f"lrc_s_{lrc_name}"] = timers.get(f"lrc_s_{lrc_name}", 0.0) + dt
        out[lrc_name] = [((start + int(i)) / FS, str(f)) for i, f in zip(lr["ic"], lr["lr_label"])]
    return out


def in_any_region(t, regions):
    return any(a / FS <= t <= b / FS for a, b in regions)


def evaluate(trials, keep_matches=False, repeat=5, context="bout"):
    systems = sorted({t["reference_system"] for t in trials})
    # warm-up (untimed): imports, pretrained model loading, numba/pywt caches
    warm = trials[0]
    for icd_cls in IC_DETECTORS.values():
        run_region(icd_cls, LR_CLASSIFIERS, warm["imu"], *warm["regions"][0], {"icd_s": 0.0, "samples": 0})
    rows = []
    for system in systems:
        sys_trials = [t for t in trials if t["reference_system"] == system]
        for icd_name, icd_cls in IC_DETECTORS.items():
            timers = {"icd_s": 0.0, "samples": 0}
            det_per_trial = []
            for tr in sys_trials:
                det = {k: [] for k in LR_CLASSIFIERS}
                # "bout": once per evaluation region (mobgap's own convention); "whole": once on the
                # whole recording, detections then filtered to the regions (what fewimu's eval does).
                runs = tr["regions"] if context == "bout" else [(0, len(tr["imu"]) - 1)]
                for start, end in runs:
                    for k, v in run_region(icd_cls, LR_CLASSIFIERS, tr["imu"], start, end, timers, repeat).items():
                        det[k].extend(v)
                det_per_trial.append(det)
            for lrc_name in LR_CLASSIFIERS:
                pooled = {"n_detected": 0, "n_reference": 0, "tp_500ms": 0, "tp_100ms": 0, "n_lr_correct": 0}
                pooled["abs_errors_s"] = []
                per_trial = []
                for tr, det in zip(sys_trials, det_per_trial):
                    d = sorted(x for x in det[lrc_name] if in_any_region(x[0], tr["regions"]))
                    c = score_counts(d, tr["ref"])
                    for k in ("n_detected", "n_reference", "tp_500ms", "tp_100ms", "n_lr_correct"):
                        pooled[k] += c[k]
                    pooled["abs_errors_s"] += c["abs_errors_s"]
                    row = {"trial": tr["name"], **metrics_from_counts(c)}
                    if keep_matches:
                        row["matches_500ms"] = [
                            {"det_s": d[i][0], "det_foot": d[i][1], "ref_s": tr["ref"][j][0],
                             "ref_foot": tr["ref"][j][1], "abs_dt_s": dt}
                            for i, j, dt in c["matches_500ms"]
                        ]  # fmt: skip
                    per_trial.append(row)
                rows.append(
                    {
                        "ic_detector": icd_name,
                        "lr_classifier": lrc_name,
                        "reference_system": system,
                        **metrics_from_counts(pooled),
                        "samples_per_s": timers["samples"] / timers["icd_s"] if timers["icd_s"] else None,
                        "lr_samples_per_s": (
                            timers["samples"] / timers[f"lrc_s_{lrc_name}"] if timers[f"lrc_s_{lrc_name}"] else None
                        ),
                        "samples": timers["samples"],
                        "trials": per_trial,
                    }
                )
    return systems, rows


# ----------------------------------------------------------------------------- output


def fmt(v, spec):
    return "-" if v is None else format(v, spec)


def print_table(dataset, rows, ours):
    cols = [
        ("ic_detector", "<17", "s"), ("lr_classifier", "<12", "s"), ("reference_system", "<13", "s"),
        ("ic_precision", ">6", ".3f"), ("ic_recall", ">6", ".3f"), ("ic_f1_500ms", ">6", ".3f"),
        ("ic_precision_100ms", ">6", ".3f"), ("ic_recall_100ms", ">6", ".3f"), ("ic_f1_100ms", ">6", ".3f"),
        ("median_timing_error_s", ">6", ".3f"), ("steps_detected_pct", ">6", ".1f"),
        ("lr_classified_pct", ">6", ".1f"), ("samples_per_s", ">10", ",.0f"),
    ]  # fmt: skip
    heads = ["ic_detector", "lr_classifier", "ref_system", "P.5", "R.5", "F1.5", "P.1", "R.1", "F1.1",
             "medErr", "steps%", "LR%", "samples/s"]  # fmt: skip
    print(f"dataset: {dataset}  (pooled over trials; .5 / .1 = tolerance 0.5 s / 0.1 s; medErr in s)")
    print(" ".join(format(h, w) for h, (_, w, _) in zip(heads, cols)))
    for r in rows + ([ours] if ours else []):
        cells = []
        for key, width, spec in cols:
            v = r.get(key)
            cells.append(format(v if spec == "s" else fmt(v, spec), width) if v is not None else format("-", width))
        print(" ".join(cells))
    print("counts (detected / reference / TP.5 / TP.1 / LR-correct):")
    for r in rows + ([ours] if ours else []):
        counts = "/".join(str(r.get(k, "-")) for k in ("n_detected", "n_reference", "tp_500ms", "tp_100ms", "n_lr_correct"))
        print(f"  {r['ic_detector']:<17} {r['lr_classifier']:<12} {r['reference_system']:<13} {counts}")


def main():
    repo = Path(__file__).resolve().parents[2]
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dataset", choices=["voisard", "mobgap"], required=True)
    ap.add_argument("--data", default=os.environ.get("FEWIMU_DATA") or str(repo / ".." / "shared" / "data"))
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--ours", help="JSON object with the same metric keys, shown as an extra row")
    ap.add_argument("--repeat", type=int, default=5, help="time each call this often, keep the fastest")
    ap.add_argument("--matches", action="store_true", help="include each trial's 0.5 s matches in the JSON")
    ap.add_argument("--context", choices=["bout", "whole"], default="bout",
                    help="run the detectors per walking bout (mobgap's convention) or on the whole recording")
    args = ap.parse_args()

    trials = (load_voisard if args.dataset == "voisard" else load_mobgap)(Path(args.data))
    systems, rows = evaluate(trials, keep_matches=args.matches, repeat=args.repeat, context=args.context)

    ours = None
    if args.ours:
        o = json.loads(Path(args.ours).read_text())
        ours = {k: o.get(k) for k in METRIC_KEYS}
        ours.update({k: o.get(k) for k in ("n_detected", "n_reference", "tp_500ms", "tp_100ms", "n_lr_correct",
                                           "samples_per_s") if k in o})  # fmt: skip
        ours.update(ic_detector="ours", lr_classifier="-", reference_system=o.get("reference_system", "-"))
        ours["trials"] = o.get("trials", [])

    if args.json:
        out = {"dataset": args.dataset, "context": args.context, "reference_systems": systems, "detectors": rows}
        if ours:
            out["ours"] = ours
        json.dump(out, sys.stdout, indent=1)
        print()
    else:
        print_table(args.dataset, rows, ours)


if __name__ == "__main__":
    main()
