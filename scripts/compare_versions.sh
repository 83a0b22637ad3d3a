#!/usr/bin/env bash
# Two gyrolab binaries on the same inputs, their --json outputs compared number by number after
# mapping the old schema's keys to the new one's (JSON schema 1 → 2: allan.points' tau/adev/
# adev_lo/adev_hi/terms → tau_s/value/lo/hi/n, deviations[].terms array → object, the top-level
# schema_version). Prints each command's verdict: identical, or the paths that differ.
#   bash scripts/compare_versions.sh OLD_BIN NEW_BIN [LOG]
# LOG defaults to the real ADIS16405 log in ../shared; the bundled sample is always compared.
set -euo pipefail
old=$1
new=$2
log=${3:-../shared/eval-data/real/adis16405_imu1.csv.gz}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
spec=assets/specs/adis16405.toml
run() { # NAME BIN ARGS…
  local name=$1 bin=$2
  shift 2
  "$bin" "$@" >"$work/$name.json" 2>"$work/$name.err" || true
}
cases=(
  "sample-allan|allan --sample --json"
  "sample-family|allan --sample --estimator oadev,mdev,hdev,ohdev,totdev --json"
  "sample-analyze|analyze --sample --json|--no-truth"
  "sample-psd|psd --sample --json"
)
if [ -f "$log" ]; then
  cases+=(
    "adis-allan|allan $log --column gyro_x_dps --json"
    "adis-channels|allan $log --channels gyro --json"
    "adis-analyze|analyze $log --column gyro_x_dps --json"
    "adis-psd|psd $log --column gyro_x_dps --json"
    "adis-check|check $log --spec $spec --json"
    "adis-check-fit|check $log --spec $spec --from fit --json"
  )
else
  echo "note: $log absent; the real log is not compared"
fi
for c in "${cases[@]}"; do
  IFS='|' read -r name args extra <<<"$c"
  # shellcheck disable=SC2086
  run "old-$name" "$old" $args
  # `extra`: flags the new binary needs for the old behaviour (the sample's truth is read now)
  # shellcheck disable=SC2086
  run "new-$name" "$new" $args ${extra:-}
done
# Kalibr's file (YAML text, compared whole) on the ADIS16405's six axes
if [ -f "$log" ]; then
  "$old" kalibr "$log" >"$work/old-kalibr.yaml" 2>/dev/null || true
  "$new" kalibr "$log" >"$work/new-kalibr.yaml" 2>/dev/null || true
  if cmp -s "$work/old-kalibr.yaml" "$work/new-kalibr.yaml"; then
    echo "adis-kalibr: identical"
  else
    echo "adis-kalibr: differs"; diff "$work/old-kalibr.yaml" "$work/new-kalibr.yaml" | head -10
  fi
fi
python3 - "$work" "${cases[@]}" <<'EOF'
import json, sys, os
work = sys.argv[1]
names = [c.split("|")[0] for c in sys.argv[2:]]
RENAME = {"tau": "tau_s", "adev": "value", "adev_lo": "lo", "adev_hi": "hi", "terms": "n"}

def upgrade(v, path=""):
    """Schema 1 → 2: the Allan points' keys, a family member's terms as an object."""
    if isinstance(v, dict):
        if "tau" in v and "adev" in v:  # an AllanPoint of schema 1, wherever it stands
            v = {RENAME.get(a, a): b for a, b in v.items()}
        out = {}
        for k, x in v.items():
            p = f"{path}.{k}"
            if k == "terms" and "deviations" in path and isinstance(x, list):
                x = {t["term"]: t for t in x}
            out[k] = upgrade(x, p)
        return out
    if isinstance(v, list):
        return [upgrade(x, path) for x in v]
    return v

def diff(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'new' if k in b else 'old'}")
            else:
                diff(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} vs {len(b)} items")
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", out)
    elif a != b:
        out.append(f"{path}: {a!r} vs {b!r}")

for n in names:
    try:
        old = json.load(open(os.path.join(work, f"old-{n}.json")))
        new = json.load(open(os.path.join(work, f"new-{n}.json")))
    except Exception as e:
        print(f"{n}: not compared ({e}; stderr: {open(os.path.join(work, f'new-{n}.err')).read()[:200]})")
        continue
    new.pop("schema_version", None)
    d = []
    diff(upgrade(old), new, "", d)
    print(f"{n}: " + ("identical after the schema mapping" if not d else f"{len(d)} differences"))
    for line in d[:8]:
        print("   ", line[:200])
EOF
