#!/usr/bin/env bash
# The envelope of issue 16: 200 simulated runs of a 1 h, 100 Hz log, each with its overlapping
# octave Allan deviation and intervals, on all cores; best of 3, whole process. Two term sets:
# N + K, and all five terms of the bundled sample (B is the simulator's Gauss–Markov bank).
#   bash benches/envelope.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-200}
cargo build --release --quiet
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for terms in "--n 0.005 --k 3e-5" "--q 0.0005 --n 0.005 --b 0.002 --k 3e-5 --r 3e-6"; do
  best=999999
  for _ in 1 2 3; do
    # shellcheck disable=SC2086
    /usr/bin/time -f "%e %M" -o "$work/t" target/release/gyrolab envelope $terms \
      --rate 100 --duration 3600 --runs "$RUNS" --json > "$work/env.json"
    read -r s m < "$work/t"
    if awk "BEGIN{exit !($s < $best)}"; then best=$s; mem=$m; fi
  done
  echo "envelope ($terms) of $RUNS runs of 3600 s at 100 Hz on $(nproc) cores: $best s, peak $mem KB"
  python3 -c "import json,sys; e=json.load(open(sys.argv[1])); print('  pooled 68 % coverage', e['coverage68_pooled'])" "$work/env.json" 2>/dev/null || true
done
