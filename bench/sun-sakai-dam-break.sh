#!/bin/bash
# The full variants of cases/sunSakaiDamBreak (the paper's set-up, Sun & Sakai 2015) and every
# figure and table of its README: each run in its own copy of the committed case under WORK
# (default build/sunSakaiDamBreak), its CPU time from /usr/bin/time in WORK/<run>/time.txt,
# then cases/sunSakaiDamBreak/plot.py over every run found there and the ParaView snapshots of
# the coarse run (snapshot.py). Needs a built solver (./Allrun --build-only).
#
#   bench/sun-sakai-dam-break.sh [--work DIR] [--fine-end-time T] [RUN ...]
#
# RUN is one of (default: all, in this order)
#   quick             the quick variant (20 x 10 x 30 cells, 0.4 s), for comparison
#   coarse            40 x 20 x 60, isoAdvector, no smoothing, 0.4 s
#   coarseMULES       the same with MULES
#   waterOnly         the coarse mesh without particles
#   fine              80 x 40 x 120 (384,000 cells), no smoothing, to --fine-end-time (default 0.4;
#                     about 10 s CPU per ms of flow on a 2-core machine)
#   fineSmoothing     the fine mesh with smoothing, lambda = 3 dp, to --fine-end-time (about 15 s
#                     CPU per ms of flow)
# A run whose log ends with 'End' is not run again (remove WORK/<run> to rerun it).
set -euo pipefail
here=$(cd "${0%/*}" && pwd -P)
root=$(dirname "$here")
case=$root/cases/sunSakaiDamBreak

work=$root/build/sunSakaiDamBreak
fineEnd=0.4
runs=()
while [ "$#" -gt 0 ]
do
    case "$1" in
    --work) work=$2; shift ;;
    --fine-end-time) fineEnd=$2; shift ;;
    quick | coarse | coarseMULES | waterOnly | fine | fineSmoothing) runs+=("$1") ;;
    -h | --help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench/sun-sakai-dam-break.sh: unknown run or option '$1' (see --help)" 1>&2; exit 1 ;;
    esac
    shift
done
[ "${#runs[@]}" -gt 0 ] || runs=(quick coarse coarseMULES waterOnly fine fineSmoothing)
if [ -z "${WM_PROJECT_DIR:-}" ]
then
    [ -f "$root/build/env.sh" ] || { echo "bench/sun-sakai-dam-break.sh: run ./Allrun --build-only first" 1>&2; exit 1; }
    # shellcheck disable=SC1091
    . "$root/build/env.sh"
fi

options() {
    case "$1" in
    quick) echo "-quick" ;;
    coarse) echo "-full -mesh coarse" ;;
    coarseMULES) echo "-full -mesh coarse -MULES" ;;
    waterOnly) echo "-full -mesh coarse -waterOnly" ;;
    fine) echo "-full -mesh fine -endTime $fineEnd" ;;
    fineSmoothing) echo "-full -mesh fine -smoothing -endTime $fineEnd" ;;
    esac
}

mkdir -p "$work"
for run in "${runs[@]}"
do
    dir=$work/$run
    if [ -f "$dir/log.demIsoFoam" ] && tail -n 3 "$dir/log.demIsoFoam" | grep -q '^End'
    then
        echo "$run: done already ($dir)"
        continue
    fi
    rm -rf "$dir"
    mkdir -p "$dir"
    # The case as committed (whatever has been run in cases/)
    (cd "$case" && git ls-files -z . | xargs -0 cp --parents -t "$dir")
    echo "$run: $(options "$run") in $dir"
    # shellcheck disable=SC2046
    /usr/bin/time -f "%U %S %e" -o "$dir/time.txt" "$dir/Allrun" $(options "$run") > "$dir/log.Allrun" 2>&1 \
        || { echo "$run failed: see $dir/log.*" 1>&2; exit 1; }
    read -r user system wall < "$dir/time.txt"
    echo "$run: CPU $(awk -v u="$user" -v s="$system" 'BEGIN {print u + s}') s, wall $wall s"
done

/usr/bin/python3 "$case/plot.py" "$work"
[ ! -d "$work/coarse" ] || "$root/tools/pvbatch-headless" "$case/snapshot.py" "$work/coarse" "$case"
