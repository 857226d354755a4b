#!/bin/sh
# Writes a small particle series with rust-dem and opens it with ParaView's pvbatch, checking the
# time steps, point counts, arrays and values ParaView reads. Run from anywhere:
#   bench/check-vtp-paraview.sh
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${TMPDIR:-/tmp}/rust-dem-vtp-check
rm -rf "$out"
cd "$here/../rust-dem"
line=$(cargo run --quiet --release --example vtp_sample -- "$out")
echo "$line"
count=${line%% *}
"$here/../tools/pvbatch-headless" "$here/check_vtp_paraview.py" "$out/particles.vtp.series" "$count"
