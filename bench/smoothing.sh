#!/bin/bash
# Cost of the smoothing of one fluid step (paper eq. 14) on the meshes of cases/sunSakaiDamBreak,
# lambda = 3 dp = 8.1 mm: the reference solve (Jacobi-preconditioned CG, one field after the
# other, U smoothed twice per step) and the default one (direct solve where the matrix is
# factorised, else DIC-preconditioned CG with the fields of a call together, U once) side by side
# in one process on the same fields (rust-dem/examples/smoothing_bench.rs). Prints the CPU and
# wall seconds per fluid step of each, their ratio, the CG iterations, the largest difference
# between the two results, the integrals and the smallest smoothed solid fraction.
#
#   bench/smoothing.sh [--mesh fine|coarse|quick] [--repeat N] [--threads N]
#                      (defaults: fine = 80 x 40 x 120 cells, 1 repeat, 1 thread)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
args=()
while [ $# -gt 0 ]; do
    case "$1" in
        --mesh | --repeat | --threads) args+=("$1" "$2"); shift 2 ;;
        -h | --help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "bench/smoothing.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done
cd "$root"
cargo build --release -q -p rust-dem --example smoothing_bench
"${CARGO_TARGET_DIR:-$root/target}/release/examples/smoothing_bench" "${args[@]}"
