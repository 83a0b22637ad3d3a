#!/usr/bin/env bash
# The README's screenshot: the real window under Xvfb on a real log, captured with ImageMagick.
#   apt-get install xvfb imagemagick xdotool; bash scripts/screenshot.sh [LOG] [OUT.png]
set -euo pipefail
cd "$(dirname "$0")/.."
log=${1:-../shared/eval-data/real/adis16405_imu1.csv.gz}
out=${2:-assets/screenshot.png}
cargo build --release --quiet
export XDG_CONFIG_HOME=$(mktemp -d) XDG_DATA_HOME=$(mktemp -d)   # no persisted state
xvfb-run -a -s "-screen 0 1400x900x24" bash -c "
  target/release/gyrolab gui '$log' --spec assets/specs/adis16405.toml &
  pid=\$!
  sleep \${WAIT:-40}
  # the datasheet check's 'five-term fit'
  xdotool mousemove 158 454 click 1; sleep 2
  xdotool mousemove 1390 890; sleep 1
  import -window root '$out'
  kill \$pid
"
echo "wrote $out"
