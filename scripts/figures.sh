#!/usr/bin/env bash
# The README's figure exports: `gyrolab analyze --figures` on the real ADIS16405 log (../shared),
# quantised to 128 colours by ImageMagick to keep the repository small.
#   apt-get install imagemagick; bash scripts/figures.sh [LOG]
set -euo pipefail
cd "$(dirname "$0")/.."
log=${1:-../shared/eval-data/real/adis16405_imu1.csv.gz}
cargo build --release --quiet
tmp=$(mktemp -d)
target/release/gyrolab analyze "$log" --figures "$tmp" > /dev/null
mkdir -p assets/figures
for f in allan psd acf pacf traces_raw traces_model resid_hist qq ljung_box roots; do
  convert "$tmp/$f.png" -strip -colors 128 "PNG8:assets/figures/adis16405_$f.png"
done
echo "wrote assets/figures/adis16405_*.png"
