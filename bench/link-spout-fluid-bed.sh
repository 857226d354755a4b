#!/bin/bash
# The fully 3D spout-fluid bed of Link et al. (2008), the full variant of cases/linkSpoutFluidBed
# (21 x 14 x 100 cells, 44,800 beads): runs it on a copy of the committed case and regenerates the
# case's figures and tables (profiles.png, spoutMap.png, profiles.md, spoutAnnulus.png,
# snapshot.png in cases/linkSpoutFluidBed). Options:
#   --end T      simulated time (default: the case's endTime, 1 s)
#   --start T0   start of the time-average of the figures (default 0.1 s)
#   --work DIR   run in DIR (default: a new directory under /tmp). When DIR holds a run of the case
#                already, it continues from its latest time (startFrom latestTime) up to --end
#   --no-run     only regenerate the figures from the run in --work DIR
# Needs the build (./Allrun --build-only), Debian's python3-matplotlib, and ParaView's pvbatch
# with tools/pvbatch-headless for the snapshots. Prints the CPU time of the run (the solver's ExecutionTime).
set -euo pipefail
here=$(cd "${0%/*}" && pwd -P)
root=$(dirname "$here")
case_dir="$root/cases/linkSpoutFluidBed"
end="" start=0.1 work="" run=yes
while [ $# -gt 0 ]; do
    case "$1" in
        --end) end=$2; shift 2 ;;
        --start) start=$2; shift 2 ;;
        --work) work=$2; shift 2 ;;
        --no-run) run=no; shift ;;
        -h | --help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "bench/link-spout-fluid-bed.sh: unknown option '$1' (see --help)" 1>&2; exit 1 ;;
    esac
done
# The OpenFOAM environment of this checkout's build, unless one is loaded already
if [ -z "${WM_PROJECT_DIR:-}" ] || ! command -v demIsoFoam >/dev/null; then
    [ -f "$root/build/env.sh" ] || { echo "bench/link-spout-fluid-bed.sh: run ./Allrun --build-only first" 1>&2; exit 1; }
    # shellcheck disable=SC1091
    . "$root/build/env.sh"
fi
[ -n "$work" ] || work=$(mktemp -d /tmp/linkSpoutFluidBed.XXXXXX)/case

if [ "$run" = yes ]; then
    if [ -f "$work/log.demIsoFoam" ]; then
        echo "Continuing the run in $work"
        [ -z "$end" ] || foamDictionary -entry endTime -set "$end" "$work/system/controlDict" >/dev/null
        n=$(ls "$work"/log.demIsoFoam* | wc -l)
        (cd "$work" && demIsoFoam > "log.demIsoFoam.$n" 2>&1)
    else
        echo "Running the full variant in $work"
        /usr/bin/python3 -c "import sys; sys.path.insert(0, '$root/tests'); \
from foam_case import copy_case; copy_case('$case_dir', '$work')"
        [ -z "$end" ] || foamDictionary -entry endTime -set "$end" "$work/system/controlDict" >/dev/null
        "$work/Allrun" -full
    fi
    # The last ExecutionTime of each log (a continued run starts from 0 again)
    awk '/^ExecutionTime/ { cpu[FILENAME] = $3; wall[FILENAME] = $7 }
        END { for (f in cpu) { c += cpu[f]; w += wall[f] }
              printf "demIsoFoam: %.0f s CPU, %.0f s wall\n", c, w }' "$work"/log.demIsoFoam*
fi

/usr/bin/python3 "$case_dir/plotProfiles.py" "$work" --start "$start"
"$here/../tools/pvbatch-headless" "$case_dir/snapshot.py" "$work" 0.08
echo "Figures in $case_dir; the run in $work"
