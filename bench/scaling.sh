#!/bin/bash
# Scaling of rust-dem with the number of particles: the dense-bed packing (2.5 mm glass beads on a
# simple cubic lattice, 11 wide and 48 high, resting on the floor of a closed box,
# Hertz + tangential history, dt = 5e-6 s) made longer along x to about 10^4, 10^5 and 10^6
# particles. Prints the time per particle-step of the step loop, the pairs within contact reach
# per particle (the work per particle-step: it must be the same at every size) and the bytes per
# particle (particle + neighbour + contact storage as counted by Simulation::memory_bytes, and the
# peak resident memory of the whole process).
#
# The lattice is pressed by 1e-8 of a diameter (dense_bed --pressed), so that every lattice
# neighbour touches at every size. On the exactly touching lattice (--touching) whether side
# neighbours touch is decided by the rounding of their coordinates, which grows with the length
# of the bed: 0.82 pairs within reach per particle at 10^5 and 1.38 at 10^6, a different packing.
#
#   bench/scaling.sh [--threads N] [--steps N] [--touching]   (defaults: 1 thread, 500 steps)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
threads=1
steps=500
packing=--pressed
while [ $# -gt 0 ]; do
    case "$1" in
        --threads) threads=$2; shift 2 ;;
        --steps) steps=$2; shift 2 ;;
        --touching) packing=; shift ;;
        *) echo "usage: $0 [--threads N] [--steps N] [--touching]" >&2; exit 2 ;;
    esac
done
work=$(mktemp -d "${TMPDIR:-/tmp}/scaling.XXXXXX")
trap 'rm -rf "$work"' EXIT
(cd "$here/../rust-dem" && cargo build --quiet --release --example dense_bed)
bin=${CARGO_TARGET_DIR:-$here/../target}/release/examples/dense_bed
# 11 x 48 = 528 particles per lattice column along x.
for nx in 19 189 1894; do
    echo "running $((nx * 528)) particles, $steps steps, $threads thread(s) ..."
    RAYON_NUM_THREADS=$threads "$bin" --nx "$nx" --steps "$steps" --report "$steps" --on-floor $packing > "$work/n$nx.out"
done
python3 - "$work" "${packing:---touching}" <<'PY'
import sys
work = sys.argv[1]
rows = []
for nx in (19, 189, 1894):
    v = {}
    for line in open(f"{work}/n{nx}.out"):
        p = line.split()
        v[p[0]] = p[1:]
    rows.append((int(v["particles"][0]), int(v["steps"][0]), float(v["loop_time"][0]), float(v.get("loop_cpu_time", ["nan"])[0]),
                 float(v["memory_bytes_per_particle"][0]), float(v.get("peak_resident_bytes_per_particle", ["nan"])[0]),
                 int(v["threads"][0]), float(v["pairs_within_reach_per_particle"][0])))
print()
print(f"{'particles':>10s} {'steps':>6s} {'loop s':>8s} {'cpu s':>8s} {'ns/particle-step':>17s} {'(cpu)':>8s} {'in reach/p':>11s} {'bytes/particle':>15s} {'peak RSS B/p':>13s}")
for n, steps, loop, cpu, mem, rss, threads, within in rows:
    print(f"{n:10d} {steps:6d} {loop:8.2f} {cpu:8.2f} {loop / (n * steps) * 1e9:17.1f} {cpu / (n * steps) * 1e9:8.1f} {within:11.3f} {mem:15.1f} {rss:13.1f}")
per = [loop / (n * steps) for n, steps, loop, *_ in rows]
print(f"threads {rows[0][6]}, lattice {sys.argv[2]}; largest / smallest time per particle-step: {max(per) / min(per):.2f} (wall clock)")
PY
