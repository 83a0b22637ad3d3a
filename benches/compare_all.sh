#!/usr/bin/env bash
# Every side-by-side comparison of gyrolab with the reference tools, in one run, with the date,
# the machine and each tool's version at the top: the figures of the README's speed tables
# come from one run of this script.
#   bash benches/compare_all.sh            (QUICK=1 skips the runs that take minutes: the large
#                                          inputs, the 8 h bag, the envelope and Thêo1's growth
#                                          to 10⁷)
# Needs: python3 with numpy, pandas, scipy, statsmodels, allantools and (for the bag) rosbags
#   (pip install allantools==2024.6 numpy pandas scipy statsmodels rosbags==0.11.9),
# GNU time (/usr/bin/time), and ../shared/eval-data for the real-log rows. None of these is a
# dependency of gyrolab.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "# gyrolab side-by-side benchmarks, $(date -u +%Y-%m-%dT%H:%MZ)"
echo "machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "gyrolab: $(git describe --always --dirty 2>/dev/null || echo unknown); $(rustc --version)"
python3 - <<'PY'
import importlib
for m in ["numpy", "pandas", "scipy", "statsmodels", "allantools"]:
    try:
        print(f"{m}: {importlib.import_module(m).__version__}")
    except Exception as e:
        print(f"{m}: missing ({e.__class__.__name__})")
PY
# every script builds what it runs; the first build is the long one
run() {
  echo
  echo "## $1"
  shift
  "$@" 2>&1 || echo "(failed: exit $?)"
}
run "Allan family and text logs against allantools and pandas" bash benches/compare_allantools.sh
run "Welch PSD against scipy" bash benches/compare_scipy_welch.sh
run "ARMA grid against statsmodels" bash benches/compare_statsmodels.sh
run "A lot: batch with one worker and with every core" bash benches/batch.sh
run "Six axes, one thread and two" bash benches/six_axes.sh
if [ "${QUICK:-0}" != 1 ]; then
  run "Thêo1 and TOTDEV against allantools" bash benches/total_theo.sh
  run "Peak memory on large inputs" bash benches/large_inputs.sh
  run "An 8 h, 200 Hz bag and its MCAP (needs rosbags)" bash benches/large_bag.sh
  run "The Monte-Carlo envelope" bash benches/envelope.sh
fi
