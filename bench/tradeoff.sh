#!/bin/bash
# What each setting costs and what it buys: the settings swept one at a time from a reference
# run, and a few in combination, on a settling sphere, a fixed bed, the Goldschmidt bubbling bed
# and the particle-laden dam break; for every run the error of each figure that matters and the
# CPU seconds per simulated second. Writes bench/results/<date>-tradeoff-<scene>.md and .png
# (a Pareto plot). The rows of each sweep and what every figure is: bench/tradeoff.py.
#
#   bash bench/tradeoff.sh [--quick] [--work DIR] [scene ...]
#
#   scene      settlingSphere fixedBed goldschmidt damBreak (default: all)
#   --quick    the representative subset (11 min CPU measured; the full sweep 40 min)
#   --work     scratch directory (default a new one under /tmp)
# Needs a built solver (./Allrun --build-only).
set -euo pipefail
here=$(cd "${0%/*}" && pwd -P)
[ -f "$here/../build/env.sh" ] || { echo "bench/tradeoff.sh: run ./Allrun --build-only first" 1>&2; exit 1; }
# shellcheck disable=SC1091
. "$here/../build/env.sh"
exec /usr/bin/python3 "$here/tradeoff.py" "$@"
