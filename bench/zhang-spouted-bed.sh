#!/bin/bash
# The quasi-2D spouted bed of Zhang et al. (2017), cases/zhangSpoutedBed: runs the full variant
# (./Allrun -full: 5 s) for both static bed heights, H_b = 12.4 mm and 124 mm, at the paper's
# Ug = 4.39 m/s, and for the 124 mm bed at 15 m/s (where it spouts), each in a copy of the case,
# then regenerates the case's figures and results table from the three
# (cases/zhangSpoutedBed/plot.py; averages from 1 s) and the ParaView snapshot of the spout.
# CPU and wall time of each run go to <work>/Hb<H_b>-Ug<Ug>/time.txt. Options:
#   --end T      simulated seconds of spouting instead of the full 5 s (a shorter check)
#   --start T    start of the time averages, s (default 1)
#   --work DIR   where the runs go (default build/zhangSpoutedBed); kept afterwards
# Needs a built solver (./Allrun --build-only), ParaView (pvbatch) and Xvfb (tools/pvbatch-headless).
set -euo pipefail
here=$(cd "${0%/*}" && pwd -P)
root="$here/.."
# an OpenFOAM environment with demIsoFoam already loaded is used as it is
if [ -z "${WM_PROJECT_DIR:-}" ] || ! command -v demIsoFoam > /dev/null
then
    [ -f "$root/build/env.sh" ] || { echo "bench/zhang-spouted-bed.sh: run ./Allrun --build-only first" 1>&2; exit 1; }
    # shellcheck disable=SC1091
    . "$root/build/env.sh"
fi

end=""
start=1
work="$root/build/zhangSpoutedBed"
while [ "$#" -gt 0 ]
do
    case "$1" in
    --end) end="$2"; shift 2 ;;
    --start) start="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    *) echo "bench/zhang-spouted-bed.sh: unknown option '$1'; valid: --end T, --start T, --work DIR" 1>&2; exit 1 ;;
    esac
done

case="$root/cases/zhangSpoutedBed"
runs=()
for variant in "0.0124 4.39" "0.124 4.39" "0.124 15"
do
    set -- $variant
    hb=$1 ug=$2
    run="$work/Hb$hb-Ug$ug"
    rm -rf "$run" && mkdir -p "$run"
    # the case as committed (git's files), not what has been run in it
    (cd "$case" && git ls-files -z . | xargs -0 cp --parents -t "$run")
    if [ -n "$end" ]
    then
        sed -i "s/^    -full) endTime=5; shift ;;/    -full) endTime=$end; shift ;;/" "$run/Allrun"
    fi
    echo "zhang-spouted-bed: H_b = $hb m, Ug = $ug m/s in $run"
    /usr/bin/time -f "%U user %S sys %e wall (s)" -o "$run/time.txt" "$run/Allrun" -full -Hb "$hb" -Ug "$ug"
    cat "$run/time.txt"
    runs+=("$run")
done

/usr/bin/python3 "$case/plot.py" --start "$start" "${runs[@]}"
"$root/tools/pvbatch-headless" "$case/snapshot.py" "$work/Hb0.124-Ug15" "$case/snapshot.png"
