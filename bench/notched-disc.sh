#!/bin/bash
# Interface advection of Zalesak's notched disc in solid-body rotation (cases/notchedDisc): the
# full variant, 100, 200 and 400 cells per side; demIsoFoam with isoAdvector and MULES, free and
# in a porous region (voidfraction 0.5), and OpenFOAM's interIsoFoam and interFoam on the free
# disc; then shapes.png, convergence.png and the results table of cases/notchedDisc/README.md
# from every finished run, and the ParaView snapshot.png. Finished runs are kept; options:
#   --force        rerun every run
#   --mesh "N ..." only these meshes (cells per side)
# Needs a built solver (./Allrun --build-only). About 30 min CPU, most of it the 400-cell runs.
set -euo pipefail
here=$(cd "${0%/*}" && pwd -P)
[ -f "$here/../build/env.sh" ] || { echo "bench/notched-disc.sh: run ./Allrun --build-only first" 1>&2; exit 1; }
options=(-full)
while [ "$#" -gt 0 ]
do
    case "$1" in
    --force) options+=(-force) ;;
    --mesh)
        [ "$#" -ge 2 ] || { echo "bench/notched-disc.sh: --mesh needs a list" 1>&2; exit 1; }
        options+=(-mesh "$2"); shift ;;
    *) echo "bench/notched-disc.sh: unknown option $1; valid: --force, --mesh \"N ...\"" 1>&2; exit 1 ;;
    esac
    shift
done
# shellcheck disable=SC1091
. "$here/../build/env.sh"
case="$here/../cases/notchedDisc"
"$case/Allrun" "${options[@]}"
"$here/../tools/pvbatch-headless" "$case/snapshot.py"
