#!/bin/bash
# The stable region of demIsoFoam's settings: a small fluidized column (200 beads of 2 mm,
# air at 2.5 m/s) run from rest over dx/dp x demTimeStepFraction and dx/dp x maxCo, each run
# classified as bounded to the end, stopped with a FatalError (its cause) or unbounded.
# Writes bench/results/<date>-stability-map.md and .png (details: bench/stability_map.py).
# Options:
#   --end T        simulated seconds of each run (default 0.1)
#   --work DIR     scratch directory (default a new one under /tmp); given again, it continues
#   --only TEXT    only the runs whose name (r<dx/dp>_chi<fraction>_co<maxCo>) contains TEXT
#   --smoothing L  every run with diffusion smoothing of length L (m); results named ...-smoothing.md
# Needs a built solver (./Allrun --build-only). Costs about 13 min of CPU with the defaults.
set -euo pipefail
here=$(cd "${0%/*}" && pwd -P)
if [ -f "$here/../build/env.sh" ]; then
    # shellcheck disable=SC1091
    . "$here/../build/env.sh"
elif [ -z "${WM_PROJECT_DIR:-}" ]; then
    echo "bench/stability-map.sh: run ./Allrun --build-only first (no build/env.sh)" 1>&2
    exit 1
fi
exec /usr/bin/python3 "$here/stability_map.py" "$@"
