#!/usr/bin/env bash
# The subject-wise figures of docs/biometrics.md (issue 22): the development sweep (LOSO
# within the development subjects only, where every choice was made), then the final
# figures — LOSO on the development subjects, train-on-development / test-on-held-out,
# and LOSO and 10-fold over steps on everyone. Not run in CI (about 25 min on two cores).
# Usage: scripts/bench/biometrics-subjects.sh [sweep|final|all] OUT_DIR
# (after `cargo build --release -p fewimu-cli` and unpack_data; FEWIMU_DATA as in lib.sh)
source "$(dirname "${BASH_SOURCE[0]}")/../lib.sh"
what="${1:-all}"
out="${2:-$ROOT/target/biometrics-subjects}"
mkdir -p "$out"
S="$FEWIMU_DATA_UNPACKED/sisfall_gait/sisfall_gait"
V="$FEWIMU_DATA/voisard2023_ipol_gait_imu"
B="${FEWIMU_BIN:-$ROOT/target/release/fewimu}"
[ -d "$S" ] || die "SisFall is not unpacked at $S (unpack_data)"
if [ "$what" = sweep ] || [ "$what" = all ]; then
  step "development sweep: LOSO on the development subjects, 200 trees"
  for d in none 6; do
    for c in all all:grouped gait gait:grouped gait-step gait-step:grouped all+gait all+gait:grouped; do
      n="${c//[:+]/_}_d$d"
      extra=()
      [ "$d" != none ] && extra=(--max-depth "$d")
      "$B" biometrics eval --dataset sisfall "$S" --split dev --task gender,age_group,height_cm,age_years \
        --validation loso --trees 200 --threads 2 --method candidate --candidate "$c" "${extra[@]}" --json > "$out/sweep_sis_$n.json"
      "$B" biometrics eval --dataset voisard "$V" --split dev --sensor lb --task gender,height_cm,age_years,age_group \
        --validation loso --trees 200 --threads 2 --method candidate --candidate "$c" "${extra[@]}" --json > "$out/sweep_voi_$n.json"
    done
  done
fi
if [ "$what" = final ] || [ "$what" = all ]; then
  step "final figures: dissertation and gait, 400 trees"
  common=(--task gender,height,age,age_group,height_cm,age_years --features all --method dissertation,gait --trees 400 --threads 2 --json)
  "$B" biometrics eval --dataset sisfall "$S" --split dev --validation loso "${common[@]}" > "$out/sis_dev_loso.json"
  "$B" biometrics eval --dataset voisard "$V" --sensor lb --split dev --validation loso "${common[@]}" > "$out/voi_dev_loso.json"
  "$B" biometrics eval --dataset sisfall "$S" --holdout-split "${common[@]}" > "$out/sis_holdout.json"
  "$B" biometrics eval --dataset voisard "$V" --sensor lb --holdout-split "${common[@]}" > "$out/voi_holdout.json"
  "$B" biometrics eval --dataset voisard "$V" --sensor lb,lf,rf --validation loso,10fold "${common[@]}" > "$out/voi_all.json"
  "$B" biometrics eval --dataset sisfall "$S" --validation loso,10fold "${common[@]}" > "$out/sis_all.json"
fi
note "written to $out"
