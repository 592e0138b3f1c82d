#!/usr/bin/env python3
"""Oracle: fewimu's soft-biometrics random forests beside scikit-learn's, on the same rows and folds.

A benchmark baseline for `crates/biometrics` (dissertation ch. 4, issue 7). It is not part of the
product and is not run in CI. It feeds the feature matrix and the folds that `fewimu biometrics
features` exports to scikit-learn's RandomForestClassifier / RandomForestRegressor with the
dissertation's hyper-parameters, runs `fewimu biometrics eval`, and prints both side by side. The
target: our classification rate within 2 percentage points of scikit-learn's on every row, and our
training faster than scikit-learn single-threaded.

Install (once, outside the repo):

    python3 -m venv /work/venv-sk && /work/venv-sk/bin/pip install scikit-learn==1.9.1 numpy scipy

Run (from the repo root, after `cargo build --release -p fewimu-cli`):

    /work/venv-sk/bin/python scripts/bench/biometrics_sklearn.py                  # everything (long)
    /work/venv-sk/bin/python scripts/bench/biometrics_sklearn.py --quick          # gender + height, lb
    /work/venv-sk/bin/python scripts/bench/biometrics_sklearn.py --task gender --sensor lb,rf --json out.json
    /work/venv-sk/bin/python scripts/bench/biometrics_sklearn.py --anchor         # fit/predict speed only

Without the CLI (development, or to re-score saved outputs):

    ... biometrics_sklearn.py --make-synthetic /tmp/steps.csv            # write a synthetic steps.csv, exit
    ... biometrics_sklearn.py --steps /tmp/steps.csv                      # scikit-learn side only
    ... biometrics_sklearn.py --steps steps.csv --ours-json eval.json     # ours read from a file
    ... biometrics_sklearn.py --anchor --ours-json bench.json

Options:
    --data DIR         the Voisard data (default: $FEWIMU_DATA/voisard2023_ipol_gait_imu, FEWIMU_DATA
                       defaulting to ../shared/data relative to the repo root)
    --fewimu PATH      the CLI (default: target/release/fewimu in the repo)
    --steps CSV        read this feature export instead of running `fewimu biometrics features`
    --steps-out DIR    run the export into DIR and keep DIR/steps.csv (default: a temporary folder)
    --ours-json FILE   read our results (`fewimu biometrics eval --json`, or with --anchor
                       `fewimu biometrics bench --json`) from FILE instead of running the CLI
    --no-ours          scikit-learn side only
    --seed N (0)       random_state of every scikit-learn forest (passed to ours as --seed if not 0)
    --trees N (400)    n_estimators (passed to ours as --trees if not 400)
    --seeds K (1)      both sides with forest seeds seed … seed+K−1 over the same folds, means compared
                       (ours via --seed/--fold-seed): the 2 pp target read on means, not on one
                       draw of each side's randomness
    --sk-seeds K (1)   run scikit-learn with seeds seed … seed+K−1 (K times as long): its figure is
                       the mean, and a "skl spread" column gives max − min over the seeds, i.e. how
                       far scikit-learn is from itself. Worth it before reading a delta near 2 pp:
                       on small rows (one foot, one gender, leave-one-subject-out) two seeds of
                       scikit-learn alone can differ by more than 2 pp
    --sensor, --task, --features, --validation   filters, repeatable or comma lists, applied to both
                       sides (passed to `fewimu biometrics eval`; if it rejects them with a usage error,
                       everything is run and filtered here)
    --quick            --task gender,height --sensor lb (unless given)
    --json OUT         write everything machine-readable to OUT
    --check            exit 1 if a classification row is off by more than 2 pp, a row's row count or
                       skip status differs between the two sides, or our total training is not faster

What the scikit-learn side does, from steps.csv (one row per step; columns subject, trial, sensor,
start, end, gender, height_cm, age_years, the 56 features, then fold_<task> for every task: the
row's stratified-10-fold index 0-9 for that task among the rows of its sensor, or -1):
  * tasks: gender (F=0, M=1); height (<=170, 170<h<180, >=180 cm); age (<40, 40-49, >=50 years);
    height_female/height_male/age_female/age_male (the same classes, that gender's rows only);
    height_cm, age_years (regression). Rows with the label missing are not in the task.
    A task/sensor/feature set whose rows hold fewer than 2 classes (values) is skipped.
  * feature sets: all (56), acc (step_length_frames, step_duration_s + the 27 acc_*), gyr (2 + 27 gyr_*).
  * validations, per sensor: 10fold (fold k of the fold_<task> column tested on a forest trained on
    the others), subject (leave one subject out). Predictions of all folds are pooled; a fold whose
    training rows hold one class only is skipped and counted (its rows are not scored).
  * RandomForestClassifier / RandomForestRegressor(n_estimators=400, max_features=7, max_depth=None,
    min_samples_split=2, bootstrap=True, n_jobs=1, random_state=seed), on float32 features (what
    scikit-learn's trees use; converted before timing). train s = the sum of fit() wall times over
    the folds of the row. Metrics: classification rate % of the pooled predictions; RMSE (cm or
    years) for regression; the confusion matrix (rows true, columns predicted) in the JSON.
  * checks of the export: fold columns that disagree with the labels (a labelled row with fold -1
    or the reverse), fold class counts that differ by more than 1 between folds (scikit-learn's
    StratifiedKFold never does), non-finite features. Printed as warnings.

Table: delta = ours - scikit-learn (pp for rates, cm or years for RMSE); ratio = scikit-learn train
s / ours train s (> 1: ours is faster). Rows flagged: |delta| > 2 pp, different n_rows, one side
skipped and not the other, a row missing from ours. The summary gives the rows within 2 pp, the
worst delta, total training seconds of the rows both sides ran, and their ratio.

--anchor: RandomForestClassifier(n_estimators=400, max_features=7, n_jobs=1, random_state=seed) fit on a
10,000 x 56 matrix of uniform [0, 1) values with random 0/1 labels (numpy.random.default_rng(0):
X = rng.random((10000, 56)), then y = rng.integers(0, 2, 10000)), fit seconds and batch predict
us/row on the same matrix; then `fewimu biometrics bench --rows 10000 --cols 56 --trees 400 --json`
({"fit_s", "predict_us_per_row"}), and the ratios scikit-learn/ours.

Runtime (scikit-learn 1.9.1 on a 2-core machine, nothing else running): about 1 s per 400-tree forest
of ~650 steps, so --quick takes about 2 min and everything about 15-20 min (K times that with
--sk-seeds K); --anchor about 30 s (scikit-learn: fit 28 s, predict 59 us/row). Timings are wall
clock: run it on an idle machine.

Depends on the standard library, numpy and scikit-learn only.
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import sklearn
from sklearn.ensemble import RandomForestClassifier, RandomForestRegressor

REPO = Path(__file__).resolve().parents[2]
SENSORS = ["lb", "lf", "rf"]
AXES = ["acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z"]
STATS = ["mean", "std", "min", "max", "rms", "entropy", "energy", "energy_ratio", "max_fft_amplitude"]
FEATURE_NAMES = ["step_length_frames", "step_duration_s"] + [f"{a}_{s}" for a in AXES for s in STATS]
FEATURE_SETS = {
    "all": list(range(56)),
    "acc": [0, 1] + list(range(2, 2 + 27)),
    "gyr": [0, 1] + list(range(2 + 27, 2 + 54)),
}
# task -> (kind, target column, gender restriction, class names or unit)
TASKS = {
    "gender": ("class", "gender", None, ["F", "M"]),
    "height": ("class", "height_cm", None, ["<=170", "171-179", ">=180"]),
    "age": ("class", "age_years", None, ["<40", "40-49", ">=50"]),
    "height_female": ("class", "height_cm", "F", ["<=170", "171-179", ">=180"]),
    "height_male": ("class", "height_cm", "M", ["<=170", "171-179", ">=180"]),
    "age_female": ("class", "age_years", "F", ["<40", "40-49", ">=50"]),
    "age_male": ("class", "age_years", "M", ["<40", "40-49", ">=50"]),
    "height_cm": ("reg", "height_cm", None, "cm"),
    "age_years": ("reg", "age_years", None, "years"),
}
VALIDATIONS = ["10fold", "subject"]
META = ["subject", "trial", "sensor", "start", "end", "gender", "height_cm", "age_years"]
HEADER = META + FEATURE_NAMES + [f"fold_{t}" for t in TASKS]
TOL_PP = 2.0


# ----------------------------------------------------------------------------- labels


def height_class(h):
    return 0 if h <= 170 else (1 if h < 180 else 2)


def age_class(a):
    return 0 if a < 40 else (1 if a < 50 else 2)


def task_labels(task, d):
    """(mask of the task's rows, target per row: class index, or value for regression)."""
    kind, col, gender, _ = TASKS[task]
    n = len(d["gender"])
    y = np.full(n, np.nan)
    if col == "gender":
        y[d["gender"] == "F"] = 0
        y[d["gender"] == "M"] = 1
    else:
        v = d[col]
        ok = ~np.isnan(v)
        if kind == "reg":
            y[ok] = v[ok]
        else:
            f = height_class if col == "height_cm" else age_class
            y[ok] = [f(x) for x in v[ok]]
    mask = ~np.isnan(y)
    if gender is not None:
        mask &= d["gender"] == gender
    return mask, y


# ----------------------------------------------------------------------------- steps.csv


def read_steps(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        rows = list(r)
    missing = [c for c in HEADER if c not in header]
    if missing:
        sys.exit(f"{path}: missing columns {missing}")
    got = [c for c in header if c in FEATURE_NAMES]
    if got != FEATURE_NAMES:
        k = next(i for i, (g, e) in enumerate(zip(got, FEATURE_NAMES)) if g != e)
        sys.exit(f"{path}: feature column {k + 1} is {got[k]!r}, expected {FEATURE_NAMES[k]!r} (order of Table 4.4)")
    ix = {c: i for i, c in enumerate(header)}
    for k, row in enumerate(rows):
        if len(row) != len(header):
            sys.exit(f"{path}: line {k + 2}: {len(row)} fields, header has {len(header)}")

    def col(name, conv):
        j = ix[name]
        return [conv(row[j], k) for k, row in enumerate(rows)]

    def num(s, k):
        s = s.strip()
        if s == "":
            return math.nan
        try:
            return float(s)
        except ValueError:
            sys.exit(f"{path}: line {k + 2}: not a number: {s!r}")

    d = {
        "subject": np.array(col("subject", lambda s, k: s.strip())),
        "trial": np.array(col("trial", lambda s, k: s.strip())),
        "sensor": np.array(col("sensor", lambda s, k: s.strip())),
        "gender": np.array(col("gender", lambda s, k: s.strip().upper())),
        "height_cm": np.array(col("height_cm", num), dtype=float),
        "age_years": np.array(col("age_years", num), dtype=float),
    }
    x = np.array([[num(row[ix[c]], k) for c in FEATURE_NAMES] for k, row in enumerate(rows)], dtype=float)
    d["X"] = x.reshape(len(rows), len(FEATURE_NAMES))
    for t in TASKS:
        d[f"fold_{t}"] = np.array(col(f"fold_{t}", lambda s, k: int(float(s)) if s.strip() else -1), dtype=int)
    bad = set(d["sensor"]) - set(SENSORS)
    if bad:
        sys.exit(f"{path}: unknown sensors {sorted(bad)}")
    return d


def export_warnings(d, tasks, sensors):
    out = []
    nonfinite = ~np.isfinite(d["X"])
    if nonfinite.any():
        cols = sorted({FEATURE_NAMES[j] for j in np.nonzero(nonfinite)[1]})
        out.append(f"{int(nonfinite.sum())} non-finite feature values (columns {', '.join(cols)})")
    for t in tasks:
        mask, y = task_labels(t, d)
        fold = d[f"fold_{t}"]
        for s in sensors:
            ins = d["sensor"] == s
            a = int((ins & mask & (fold < 0)).sum())
            b = int((ins & ~mask & (fold >= 0)).sum())
            c = int((ins & (fold > 9)).sum())
            if a or b or c:
                out.append(f"fold_{t} / {s}: {a} task rows with fold -1, {b} non-task rows with a fold, {c} folds > 9")
            if TASKS[t][0] == "class":
                sel = ins & mask & (fold >= 0)
                for k in np.unique(y[sel]):
                    counts = [int(((y == k) & sel & (fold == f)).sum()) for f in range(10)]
                    if max(counts) - min(counts) > 1:
                        out.append(f"fold_{t} / {s}: class {int(k)} per fold {counts} (not stratified)")
    return out


def make_synthetic(out, participants, seed=0):
    """A steps.csv of random features with subject- and label-dependent offsets (for development)."""
    from sklearn.model_selection import StratifiedKFold

    subs = []
    with open(participants, newline="") as f:
        for r in csv.DictReader(f):
            subs.append((r["subject"], r["gender"], r["height_cm"], r["age_years"], int(r["footsteps_staged"])))
    rng = np.random.default_rng(seed)
    rows = []
    for subj, g, h, a, steps in subs:
        offset = rng.normal(0, 0.6, 54)
        hv = float(h) if h else 172.0
        for sensor in SENSORS:
            for trial in (1, 2):
                n = steps // 2 if sensor == "lb" else steps // 4
                start = 100
                for _ in range(n):
                    length = int(rng.integers(45, 75) + (hv - 172) / 4)
                    f = rng.normal(0, 1, 54) + offset
                    f[:5] += 0.8 * (g == "M")
                    f[5:10] += (hv - 172) / 8
                    f[27:32] += (float(a) - 50) / 12
                    rows.append([subj, trial, sensor, start, start + length, g, h, a, length, length / 100.0] + list(f))
                    start += length
    d = {
        "sensor": np.array([r[2] for r in rows]),
        "gender": np.array([r[5] for r in rows]),
        "height_cm": np.array([float(r[6]) if r[6] else math.nan for r in rows]),
        "age_years": np.array([float(r[7]) if r[7] else math.nan for r in rows]),
    }
    folds = {t: np.full(len(rows), -1) for t in TASKS}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # classes with fewer than 10 members
        for t in TASKS:
            mask, y = task_labels(t, d)
            for s in SENSORS:
                idx = np.nonzero(mask & (d["sensor"] == s))[0]
                if len(idx) < 10:
                    continue
                skf = StratifiedKFold(10, shuffle=True, random_state=seed)
                for k, (_, test) in enumerate(skf.split(idx, y[idx].astype(str))):
                    folds[t][idx[test]] = k
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(HEADER)
        for i, r in enumerate(rows):
            w.writerow(r[:10] + [f"{v:.6g}" for v in r[10:]] + [int(folds[t][i]) for t in TASKS])
    print(f"wrote {len(rows)} synthetic steps of {len(subs)} subjects to {out}", file=sys.stderr)


# ----------------------------------------------------------------------------- scikit-learn side


def forest(kind, trees, seed):
    cls = RandomForestClassifier if kind == "class" else RandomForestRegressor
    return cls(n_estimators=trees, max_features=7, max_depth=None, min_samples_split=2,
               bootstrap=True, n_jobs=1, random_state=seed)  # fmt: skip


def run_sklearn(d, task, sensor, fset, validation, trees, seed):
    kind, _, _, classes = TASKS[task]
    mask, y = task_labels(task, d)
    sel = mask & (d["sensor"] == sensor)
    if validation == "10fold":
        sel &= d[f"fold_{task}"] >= 0
    idx = np.nonzero(sel)[0]
    res = {"n_rows": int(len(idx)), "n_tested": 0, "folds": 0, "folds_skipped": 0, "train_seconds": 0.0,
           "class_rate_pct": None, "rmse": None, "confusion": None, "skipped": None}  # fmt: skip
    if len(np.unique(y[idx])) < 2:
        res["skipped"] = "one class" if kind == "class" else "one value"
        return res
    X = np.ascontiguousarray(d["X32"][idx][:, FEATURE_SETS[fset]])
    yy = y[idx] if kind == "reg" else y[idx].astype(int)
    groups = d[f"fold_{task}"][idx] if validation == "10fold" else d["subject"][idx]
    pred = np.full(len(idx), np.nan)
    for g in np.unique(groups):
        test = groups == g
        train = ~test
        if not train.any():
            continue
        res["folds"] += 1
        if kind == "class" and len(np.unique(yy[train])) < 2:
            res["folds_skipped"] += 1
            continue
        m = forest(kind, trees, seed)
        Xtr, ytr = np.ascontiguousarray(X[train]), yy[train]
        t0 = time.perf_counter()
        m.fit(Xtr, ytr)
        res["train_seconds"] += time.perf_counter() - t0
        pred[test] = m.predict(X[test])
    done = ~np.isnan(pred)
    res["n_tested"] = int(done.sum())
    if not done.any():
        res["skipped"] = "every fold skipped"
        return res
    if kind == "class":
        p, t = pred[done].astype(int), yy[done]
        res["class_rate_pct"] = 100.0 * float((p == t).mean())
        k = len(classes)
        cm = np.zeros((k, k), dtype=int)
        np.add.at(cm, (t, p), 1)
        res["confusion"] = cm.tolist()
    else:
        res["rmse"] = float(np.sqrt(np.mean((pred[done] - yy[done]) ** 2)))
    return res


def run_sklearn_seeds(d, key, trees, seed, n_seeds):
    """run_sklearn with seeds seed … seed+n_seeds−1: metric and train s are the means, the
    confusion the first seed's; `per_seed` and `spread` (max − min) show the seed-to-seed scatter."""
    runs = [run_sklearn(d, *key, trees, seed + k) for k in range(n_seeds)]
    res = dict(runs[0])
    if n_seeds > 1 and res["skipped"] is None:
        metric = "class_rate_pct" if res["class_rate_pct"] is not None else "rmse"
        vals = [r[metric] for r in runs]
        res[metric] = float(np.mean(vals))
        res["train_seconds"] = float(np.mean([r["train_seconds"] for r in runs]))
        res["per_seed"] = vals
        res["spread"] = max(vals) - min(vals)
    return res


# ----------------------------------------------------------------------------- ours


def fewimu_cmd(args):
    exe = Path(args.fewimu) if args.fewimu else REPO / "target" / "release" / "fewimu"
    if not exe.exists():
        sys.exit(f"{exe} not found: cargo build --release -p fewimu-cli, or --fewimu PATH, or --steps/--ours-json")
    return [str(exe)]


def run(cmd, **kw):
    print("$ " + " ".join(cmd), file=sys.stderr)
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def export_steps(args, tmp):
    p = run(fewimu_cmd(args) + ["biometrics", "features", "--dataset", "voisard", str(args.data), "--out", tmp])
    if p.returncode != 0:
        sys.exit(f"fewimu biometrics features failed ({p.returncode}):\n{p.stderr}")
    return Path(tmp) / "steps.csv"


def extra_params(args):
    e = []
    if args.seed != 0:
        e += ["--seed", str(args.seed)]
    if args.trees != 400:
        e += ["--trees", str(args.trees)]
    return e


def run_ours_seeds(args, filters):
    """run_ours_eval with forest seeds seed … seed+K−1 over the exported folds (--fold-seed):
    class rate / RMSE and train s are the means over the seeds, `per_seed` and `spread` the scatter."""
    k = max(1, args.seeds)
    if k == 1:
        return run_ours_eval(args, filters)
    runs = [run_ours_eval(args, filters, forest_seed=args.seed + i) for i in range(k)]
    out = runs[0]
    for j, r in enumerate(out["rows"]):
        if r.get("skipped"):
            continue
        metric = "class_rate_pct" if r.get("class_rate_pct") is not None else "rmse"
        vals = [run["rows"][j][metric] for run in runs]
        r[metric] = float(np.mean(vals))
        r["train_seconds"] = float(np.mean([run["rows"][j]["train_seconds"] for run in runs]))
        r["per_seed"] = vals
        r["spread"] = max(vals) - min(vals)
    return out


def run_ours_eval(args, filters, forest_seed=None):
    # One thread, as scikit-learn's n_jobs=1: train_seconds are then comparable.
    # The dissertation's method only: the oracle compares the forest on the 56 features.
    base = fewimu_cmd(args) + ["biometrics", "eval", "--dataset", "voisard", str(args.data), "--json",
                               "--threads", "1", "--method", "dissertation"]  # fmt: skip
    if forest_seed is None:
        base += extra_params(args)
    else:
        # Vary the forests only: the folds stay those of the export (its seed).
        base += ["--trees", str(args.trees), "--seed", str(forest_seed), "--fold-seed", str(args.seed)]
    flt = []
    for flag, vals, full in filters:
        if vals != full:
            flt += [f"--{flag}", ",".join(vals)]
    t0 = time.perf_counter()
    p = run(base + flt)
    if p.returncode == 2 and flt:  # clap's usage error: filters not supported, run everything
        print(f"fewimu rejected the filters ({p.stderr.strip().splitlines()[0] if p.stderr.strip() else ''}); "
              "running everything", file=sys.stderr)  # fmt: skip
        p = run(base)
    if p.returncode != 0:
        sys.exit(f"fewimu biometrics eval failed ({p.returncode}):\n{p.stderr}")
    print(f"  ours: {time.perf_counter() - t0:.1f} s wall", file=sys.stderr)
    return json.loads(p.stdout)


# ----------------------------------------------------------------------------- table


def fmt(v, f="{:.1f}"):
    return "-" if v is None else f.format(v)


def compare(key, sk, ours):
    task = key[0]
    kind, _, _, unit = TASKS[task]
    row = dict(zip(["task", "sensor", "features", "validation"], key))
    row.update(kind="classification" if kind == "class" else "regression", sklearn=sk, ours=ours,
               delta=None, speed_ratio=None, flags=[])  # fmt: skip
    if ours is None:
        row["flags"].append("missing in ours")
        return row
    if (ours.get("skipped") is None) != (sk["skipped"] is None):
        row["flags"].append(f"skipped: ours {ours.get('skipped')!r}, sklearn {sk['skipped']!r}")
    both_skipped = ours.get("skipped") is not None and sk["skipped"] is not None
    if not both_skipped and ours.get("n_rows") is not None and ours["n_rows"] != sk["n_rows"]:
        row["flags"].append(f"n_rows: ours {ours['n_rows']}, sklearn {sk['n_rows']}")
    metric = "class_rate_pct" if kind == "class" else "rmse"
    if ours.get(metric) is not None and sk[metric] is not None:
        row["delta"] = ours[metric] - sk[metric]
        if kind == "class" and abs(row["delta"]) > TOL_PP:
            row["flags"].append(f"|delta| > {TOL_PP:g} pp")
    ot = ours.get("train_seconds")
    if ot and sk["train_seconds"] and ours.get("skipped") is None and sk["skipped"] is None:
        row["speed_ratio"] = sk["train_seconds"] / ot
    return row


def print_table(rows):
    spread = any("spread" in r["sklearn"] for r in rows)
    head = ["task", "sensor", "feat", "valid", "n", "ours", "sklearn"] + (["skl spread"] if spread else [])
    head += ["delta", "ours s", "skl s", "skl/ours", ""]
    lines = []
    for r in rows:
        sk, o = r["sklearn"], r["ours"] or {}
        if r["kind"] == "classification":
            u, f = " pp", "{:.1f} %"
            ostr, sstr = fmt(o.get("class_rate_pct"), f), fmt(sk["class_rate_pct"], f)
        else:
            u = " " + TASKS[r["task"]][3]
            ostr, sstr = fmt(o.get("rmse"), "{:.2f}" + u), fmt(sk["rmse"], "{:.2f}" + u)
        if sk["skipped"]:
            sstr = f"skipped: {sk['skipped']}"
        if o.get("skipped"):
            ostr = f"skipped: {o['skipped']}"
        note = "; ".join(r["flags"])
        if sk["folds_skipped"]:
            note = (note + "; " if note else "") + f"{sk['folds_skipped']}/{sk['folds']} folds skipped"
        line = [r["task"], r["sensor"], r["features"], r["validation"], str(sk["n_rows"]), ostr, sstr]
        if spread:
            line.append(fmt(sk.get("spread"), "{:.2f}" + u))
        line += [fmt(r["delta"], "{:+.2f}" + u), fmt(o.get("train_seconds"), "{:.2f}"),
                 fmt(sk["train_seconds"] or None, "{:.2f}"), fmt(r["speed_ratio"], "{:.2f}x"),
                 ("!! " if r["flags"] else "") + note]  # fmt: skip
        lines.append(line)
    w = [max(len(h), *(len(l[i]) for l in lines)) if lines else len(h) for i, h in enumerate(head)]
    right = range(4, len(head) - 1)
    print("  ".join(h.rjust(w[i]) if i in right else h.ljust(w[i]) for i, h in enumerate(head)).rstrip())
    print("  ".join("-" * w[i] for i in range(len(head) - 1)))
    for l in lines:
        print("  ".join(c.rjust(w[i]) if i in right else c.ljust(w[i]) for i, c in enumerate(l)).rstrip())


def summarize(rows, have_ours):
    cls = [r for r in rows if r["kind"] == "classification" and r["delta"] is not None]
    within = [r for r in cls if abs(r["delta"]) <= TOL_PP]
    worst = max(cls, key=lambda r: abs(r["delta"]), default=None)
    timed = [r for r in rows if r["speed_ratio"] is not None]
    ours_s = sum(r["ours"]["train_seconds"] for r in timed)
    sk_s = sum(r["sklearn"]["train_seconds"] for r in timed)
    return {
        "rows": len(rows),
        "classification_rows_compared": len(cls),
        "within_2pp": len(within),
        "worst_delta_pp": worst["delta"] if worst else None,
        "worst_row": {k: worst[k] for k in ("task", "sensor", "features", "validation")} if worst else None,
        "flagged_rows": sum(1 for r in rows if r["flags"]),
        "timed_rows": len(timed),
        "ours_train_seconds": ours_s if have_ours else None,
        "sklearn_train_seconds": sk_s if have_ours else sum(r["sklearn"]["train_seconds"] for r in rows),
        "speed_ratio_sklearn_over_ours": (sk_s / ours_s) if have_ours and ours_s > 0 else None,
    }


# ----------------------------------------------------------------------------- anchor


def anchor(args):
    rng = np.random.default_rng(0)
    X = rng.random((10000, 56))
    y = rng.integers(0, 2, 10000)
    X32 = X.astype(np.float32)
    m = RandomForestClassifier(n_estimators=args.trees, max_features=7, n_jobs=1, random_state=args.seed)
    t0 = time.perf_counter()
    m.fit(X32, y)
    fit_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    m.predict(X32)
    pred_us = (time.perf_counter() - t0) / len(X) * 1e6
    sk = {"fit_s": fit_s, "predict_us_per_row": pred_us}
    if args.no_ours:
        ours = None
    elif args.ours_json:
        ours = json.loads(Path(args.ours_json).read_text())
    else:
        cmd = fewimu_cmd(args) + ["biometrics", "bench", "--rows", "10000", "--cols", "56",
                                  "--trees", str(args.trees), "--json"]  # fmt: skip
        p = run(cmd)
        if p.returncode != 0:
            sys.exit(f"fewimu biometrics bench failed ({p.returncode}):\n{p.stderr}")
        ours = json.loads(p.stdout)
    out = {"sklearn": sk, "ours": ours, "rows": 10000, "cols": 56, "trees": args.trees}
    print(f"anchor: 10000 x 56 uniform, random 0/1 labels, {args.trees} trees, max_features 7, one thread")
    print(f"{'':10} {'fit s':>9} {'predict us/row':>15}")
    print(f"{'sklearn':10} {fit_s:9.2f} {pred_us:15.2f}")
    if ours:
        print(f"{'ours':10} {ours['fit_s']:9.2f} {ours['predict_us_per_row']:15.2f}")
        out["fit_ratio_sklearn_over_ours"] = fit_s / ours["fit_s"] if ours["fit_s"] else None
        out["predict_ratio_sklearn_over_ours"] = (
            pred_us / ours["predict_us_per_row"] if ours["predict_us_per_row"] else None
        )
        print(f"{'skl/ours':10} {fmt(out['fit_ratio_sklearn_over_ours'], '{:8.2f}x')} "
              f"{fmt(out['predict_ratio_sklearn_over_ours'], '{:14.2f}x')}")  # fmt: skip
    return out


# ----------------------------------------------------------------------------- main


def main():
    data_root = Path(os.environ.get("FEWIMU_DATA") or REPO / ".." / "shared" / "data")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--data", default=str(data_root / "voisard2023_ipol_gait_imu"))
    ap.add_argument("--fewimu")
    ap.add_argument("--steps")
    ap.add_argument("--steps-out")
    ap.add_argument("--ours-json")
    ap.add_argument("--no-ours", action="store_true")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--seeds", type=int, default=1, help="run both sides with K forest seeds (folds fixed) and compare the means")
    ap.add_argument("--trees", type=int, default=400)
    ap.add_argument("--sk-seeds", type=int, default=1)
    for name in ("sensor", "task", "features", "validation"):
        ap.add_argument(f"--{name}", action="append", default=[])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--anchor", action="store_true")
    ap.add_argument("--make-synthetic", metavar="CSV")
    args = ap.parse_args()

    if args.make_synthetic:
        make_synthetic(args.make_synthetic, Path(args.data) / "participants.csv", args.seed)
        return 0
    if args.anchor:
        out = anchor(args)
        if args.json:
            Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
        return 0

    def pick(name, full, quick=None):
        vals = [v.strip() for a in getattr(args, name) for v in a.split(",") if v.strip()]
        if not vals and args.quick and quick:
            vals = quick
        bad = [v for v in vals if v not in full]
        if bad:
            ap.error(f"--{name}: unknown {bad}; one of {full}")
        return [v for v in full if v in vals] if vals else list(full)

    sensors = pick("sensor", SENSORS, ["lb"])
    tasks = pick("task", list(TASKS), ["gender", "height"])
    fsets = pick("features", list(FEATURE_SETS))
    valids = pick("validation", VALIDATIONS)
    filters = [("sensor", sensors, SENSORS), ("task", tasks, list(TASKS)),
               ("features", fsets, list(FEATURE_SETS)), ("validation", valids, VALIDATIONS)]  # fmt: skip

    with tempfile.TemporaryDirectory(prefix="fewimu-bio-") as tmp:
        if args.steps:
            steps = Path(args.steps)
        else:
            out_dir = args.steps_out or tmp
            Path(out_dir).mkdir(parents=True, exist_ok=True)
            steps = export_steps(args, out_dir)
        d = read_steps(steps)
        if not args.steps and not args.steps_out:
            steps = "exported by fewimu biometrics features (temporary; --steps-out DIR keeps it)"
    d["X32"] = d["X"].astype(np.float32)
    print(f"{steps}: {len(d['sensor'])} steps, {len(np.unique(d['subject']))} subjects", file=sys.stderr)
    warns = export_warnings(d, tasks, sensors)

    ours_rows, have_ours = {}, not args.no_ours
    if have_ours:
        ours = json.loads(Path(args.ours_json).read_text()) if args.ours_json else run_ours_seeds(args, filters)
        # Since issue 22 each evaluation has a step and a subject row, a method, and the
        # validations are named 10fold_steps / loso: the oracle compares the step rows of
        # the dissertation's method under the old names.
        rename = {"10fold_steps": "10fold", "loso": "subject"}
        for r in ours["rows"]:
            if r.get("level") == "subject" or r.get("method", "dissertation") != "dissertation":
                continue
            v = rename.get(r["validation"], r["validation"])
            ours_rows[(r["task"], r["sensor"], r["features"], v)] = dict(r, validation=v)

    rows = []
    keys = [(t, s, f, v) for t in tasks for s in sensors for f in fsets for v in valids]
    t_all = time.perf_counter()
    for i, key in enumerate(keys):
        sk = run_sklearn_seeds(d, key, args.trees, args.seed, max(args.sk_seeds, args.seeds))
        r = compare(key, sk, ours_rows.get(key) if have_ours else None)
        if not have_ours:
            r["flags"] = []
        rows.append(r)
        val = sk["class_rate_pct"] if sk["class_rate_pct"] is not None else sk["rmse"]
        print(f"  [{i + 1}/{len(keys)}] {' '.join(key)}: sklearn {fmt(val, '{:.2f}') if not sk['skipped'] else sk['skipped']}"
              f" ({sk['train_seconds']:.1f} s)", file=sys.stderr)  # fmt: skip
    print(f"  sklearn: {time.perf_counter() - t_all:.1f} s wall", file=sys.stderr)

    summ = summarize(rows, have_ours)
    print(f"scikit-learn {sklearn.__version__}, numpy {np.__version__}; {args.trees} trees, max_features 7, "
          f"seed {args.seed}; steps: {steps}")  # fmt: skip
    print_table(rows)
    print()
    for w in warns:
        print(f"warning: {w}")
    if have_ours:
        print(f"classification rows within {TOL_PP:g} pp: {summ['within_2pp']} / {summ['classification_rows_compared']}"
              + (f"; worst delta {summ['worst_delta_pp']:+.2f} pp ({' '.join(summ['worst_row'].values())})"
                 if summ["worst_row"] else ""))  # fmt: skip
        print(f"flagged rows: {summ['flagged_rows']}")
        print(f"training over {summ['timed_rows']} rows: ours {summ['ours_train_seconds']:.2f} s, "
              f"sklearn {summ['sklearn_train_seconds']:.2f} s, sklearn/ours "
              f"{fmt(summ['speed_ratio_sklearn_over_ours'], '{:.2f}x')}")  # fmt: skip
    else:
        print(f"sklearn training: {summ['sklearn_train_seconds']:.2f} s")
    if args.json:
        out = {"sklearn_version": sklearn.__version__, "numpy_version": np.__version__, "steps_csv": str(steps),
               "params": {"n_estimators": args.trees, "max_features": 7, "max_depth": None,
                          "min_samples_split": 2, "bootstrap": True, "n_jobs": 1, "random_state": args.seed},
               "warnings": warns, "rows": rows, "summary": summ}  # fmt: skip
        Path(args.json).write_text(json.dumps(out, indent=1) + "\n")
    if args.check and have_ours:
        ratio = summ["speed_ratio_sklearn_over_ours"]
        if summ["flagged_rows"] or ratio is None or ratio <= 1:
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
