#!/bin/bash
# damBreak benchmark: demIsoFoam (voidfraction = 1) against interIsoFoam and interFoam, and MULES
# against isoAdvector, in one invocation (details: bench/damBreak.py). Needs a built solver
# (./Allrun --build-only). Options: --end-time T (s, default 0.2), --repeat N (default 3), --keep.
set -euo pipefail
here=$(cd "${0%/*}" && pwd -P)
[ -f "$here/../build/env.sh" ] || { echo "bench/damBreak.sh: run ./Allrun --build-only first" 1>&2; exit 1; }
# shellcheck disable=SC1091
. "$here/../build/env.sh"
exec python3 "$here/damBreak.py" "$@"
