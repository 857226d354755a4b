#!/bin/bash
# Side-by-side benchmark of rust-dem against LIGGGHTS 3.8.0 on the dense-bed scene
# (bench/liggghts-dense-bed.in: 31,152 glass beads of 2.5 mm on a touching cubic lattice settling
# in a closed box, Hertz + tangential history, 4,000 steps of 5e-6 s). One invocation runs, one
# after the other: LIGGGHTS on 1 MPI rank (and on 2 ranks with --mpi2), rust-dem with 1 and 2
# rayon threads; it prints particle-steps per second (from each code's loop time, set-up
# excluded), the ratios, and the kinetic energy at steps 2,000 and 4,000 of both, which must agree
# within 5 %. The exit status is 1 when they do not.
#
#   bench/dense-bed.sh [--steps N] [--mpi2]
#
# The machine may be shared: the CPU time of each run is printed too (user + system of the whole
# process for LIGGGHTS, of the step loop for rust-dem). rust-dem runs with the restitution damping
# of LIGGGHTS' hertz model (`tsuji`), see rust-dem/examples/dense_bed.rs.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
steps=4000
mpi2=0
while [ $# -gt 0 ]; do
    case "$1" in
        --steps) steps=$2; shift 2 ;;
        --mpi2) mpi2=1; shift ;;
        *) echo "usage: $0 [--steps N] [--mpi2]" >&2; exit 2 ;;
    esac
done
work=$(mktemp -d "${TMPDIR:-/tmp}/dense-bed.XXXXXX")
trap 'rm -rf "$work"' EXIT

echo "building rust-dem example dense_bed (release) ..."
(cd "$here/../rust-dem" && cargo build --quiet --release --example dense_bed)
target=${CARGO_TARGET_DIR:-$here/../target}
rust_bin=$target/release/examples/dense_bed

run_liggghts() { # $1 = ranks, $2 = output file
    local launcher=()
    [ "$1" -gt 1 ] && launcher=(mpirun --allow-run-as-root --oversubscribe -np "$1")
    (cd "$work" && /usr/bin/time -f "cpu %U %S" -o "$2.time" "${launcher[@]}" liggghts -log none \
        -var nsteps "$steps" -var spacing 0.00250 -var ztop 0.12 -in "$here/liggghts-dense-bed.in" > "$2")
}

echo "running LIGGGHTS (1 rank) ..."
run_liggghts 1 "$work/liggghts1.out"
if [ "$mpi2" = 1 ]; then
    echo "running LIGGGHTS (2 MPI ranks) ..."
    run_liggghts 2 "$work/liggghts2.out"
fi
for threads in 1 2; do
    echo "running rust-dem ($threads thread(s)) ..."
    RAYON_NUM_THREADS=$threads "$rust_bin" --steps "$steps" > "$work/rust$threads.out"
done

python3 - "$work" "$steps" "$mpi2" <<'PY'
import re, sys
work, steps, mpi2 = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1"

def liggghts(name):
    text = open(f"{work}/{name}.out").read()
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    loop, procs, nsteps, atoms = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
    ke = {int(a): float(b) for a, _, b in re.findall(r"^\s+(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s*$", text, re.M)}
    cpu = open(f"{work}/{name}.out.time").read().split()
    memory = re.search(r"Memory usage per processor = ([0-9.]+) Mbytes", text)
    return dict(loop=loop, procs=procs, steps=nsteps, atoms=atoms, ke=ke, cpu=float(cpu[1]) + float(cpu[2]),
                memory=float(memory.group(1)) * 1e6 / atoms if memory else float("nan"))

def rust(name):
    values = {}
    ke = {}
    for line in open(f"{work}/{name}.out"):
        parts = line.split()
        if parts[0] == "ke":
            ke[int(parts[1])] = float(parts[2])
        else:
            values[parts[0]] = parts[1:]
    return dict(loop=float(values["loop_time"][0]), atoms=int(values["particles"][0]), steps=int(values["steps"][0]),
                threads=int(values["threads"][0]), ke=ke, damping=values.get("restitution_damping", ["?"])[0], cpu=float(values.get("loop_cpu_time", ["nan"])[0]),
                memory=float(values["memory_bytes_per_particle"][0]),
                rss=float(values.get("peak_resident_bytes_per_particle", ["nan"])[0]))

runs = [("LIGGGHTS 3.8.0, 1 rank", liggghts("liggghts1"))]
if mpi2:
    runs.append(("LIGGGHTS 3.8.0, 2 ranks", liggghts("liggghts2")))
runs += [("rust-dem, 1 thread", rust("rust1")), ("rust-dem, 2 threads", rust("rust2"))]
ref = runs[0][1]
rust1 = [r for n, r in runs if n == "rust-dem, 1 thread"][0]
print()
print(f"dense bed: {ref['atoms']} particles, {steps} steps of 5e-6 s; rust-dem restitution damping: {runs[-1][1]['damping']}")
print(f"{'run':26s} {'loop s':>8s} {'cpu s':>8s} {'Mparticle-steps/s':>18s} {'vs LIGGGHTS 1':>14s} {'vs rust 1 thr':>14s}")
for name, r in runs:
    rate = r["atoms"] * r["steps"] / r["loop"]
    print(f"{name:26s} {r['loop']:8.2f} {r['cpu']:8.2f} {rate / 1e6:18.2f} {ref['loop'] / r['loop']:14.2f} {rust1['loop'] / r['loop']:14.2f}")
print("(ratios from loop wall time; with one thread the CPU-time ratio is "
      f"{ref['cpu'] / rust1['cpu']:.2f}; LIGGGHTS cpu includes its set-up)")
print()
ok = True
print(f"{'kinetic energy, J':26s} {'LIGGGHTS':>16s} {'rust 1 thread':>16s} {'rust 2 threads':>16s} {'rel. diff':>10s}")
rust2 = runs[-1][1]
for step in sorted(ref["ke"]):
    if step == 0 or step not in rust1["ke"]:
        continue
    a, b, c = ref["ke"][step], rust1["ke"][step], rust2["ke"][step]
    diff = abs(b - a) / abs(a)
    ok = ok and diff <= 0.05
    print(f"{'step ' + str(step):26s} {a:16.10e} {b:16.10e} {c:16.10e} {diff:10.2e}")
print(f"rust 1 vs 2 threads bit-identical KE: {all(rust1['ke'][s] == rust2['ke'][s] for s in rust1['ke'])}")
print()
print(f"memory: LIGGGHTS {ref['memory']:.0f} bytes/particle (its own report); rust-dem {rust1['memory']:.0f} bytes/particle "
      f"(particle + neighbour + contact storage), peak RSS {rust1['rss']:.0f} bytes/particle")
print("KE agreement within 5 %:", "PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)
PY
