#!/bin/bash
# Coarse graining on the Goldschmidt bubbling bed: demIsoFoam with coarseGraining k = 1, 2, 3
# (the same solid volume as 24,750 beads of 2.5 mm, as 24,750 / k^3 parcels of k x 2.5 mm), one
# after the other in one invocation: the pressure drop (mean and fluctuation), the bubble
# frequency and the bed height, each against k = 1, and the CPU seconds per simulated second.
# Writes bench/results/<date>-coarse-graining.md and .png (details: bench/coarse_graining.py).
# Options:
#   --end T        simulated seconds of each run (default 1.5)
#   --start T0     start of the averages (default 0.4 s)
#   --k K...       the factors (default 1 2 3; 1 is the reference and must be there)
#   --work DIR     scratch directory (default a new one under /tmp)
# Needs a built solver (./Allrun --build-only). Costs about 35 min of CPU with the defaults.
set -euo pipefail
here=$(cd "${0%/*}" && pwd -P)
[ -f "$here/../build/env.sh" ] || { echo "bench/coarse-graining.sh: run ./Allrun --build-only first" 1>&2; exit 1; }
# shellcheck disable=SC1091
. "$here/../build/env.sh"
exec /usr/bin/python3 "$here/coarse_graining.py" "$@"
