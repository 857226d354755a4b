//! Cost of the smoothing of one fluid step (eq. 14) on the meshes of cases/sunSakaiDamBreak, the
//! reference solve and the default one side by side in the same process, on the same fields.
//!
//! The mesh is the case's block mesh built in Rust (tank 0.2 x 0.1 x 0.3 m; `fine` 80 x 40 x 120
//! cells, dx = 2.5 mm; `coarse` 40 x 20 x 60; `quick` 20 x 10 x 30), lambda = 3 dp = 8.1 mm. The
//! fields are those the coupling smooths in one fluid step: the solid fraction of the case's
//! 3,883 beads of 2.7 mm (random centres in its bed, 0.05 x 0.1 x 0.0133 m in the corner at
//! x = 0.2 m, `divided` mapping), the fluid velocity U the particles see (a smooth vortex with a
//! jump at the water surface) and Ksl, KslUs of the beads (random beta and velocities).
//!
//! - reference: Jacobi-preconditioned CG, one field after the other, U smoothed twice per step
//!   (once for the drag on the particles, once for the new exchange fields);
//! - default: the direct solve where the matrix is factorised, else DIC-preconditioned CG with
//!   all fields of a call in one pass, U smoothed once per step.
//!
//! Prints the CPU and wall seconds of each, their ratio, the CG iterations, and checks the two
//! against each other: the largest difference relative to the field's largest value, the
//! integrals (to round-off) and the smallest smoothed solid fraction (>= 0 up to round-off).
//!
//!     cargo run --release -p rust-dem --example smoothing_bench -- [--mesh fine|coarse|quick] [--repeat N] [--threads N]

use std::time::Instant;

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rust_dem::coupling::mesh_builder::{box_mesh, BoxMeshSpec};
use rust_dem::coupling::void_fraction::VoidFractionModel;
use rust_dem::coupling::{
    assemble_exchange, balanced_fluid_velocity, smooth_exchange, CellLocator, FaceWeightScheme,
    IterativeSolver, SmoothingOperator,
};

/// User + system CPU seconds of this process (Linux /proc; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the command name in parentheses; utime and stime are fields 14 and 15.
    let after = stat.rsplit_once(')').map(|(_, rest)| rest).unwrap_or("");
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks = |index: usize| {
        fields
            .get(index)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    // USER_HZ is 100 on Linux.
    (ticks(11) + ticks(12)) / 100.0
}

struct StepFields {
    solid_volume: Vec<f64>,
    velocity: Vec<Vector3<f64>>,
    exchange: rust_dem::coupling::ExchangeFields,
    weights: rust_dem::coupling::void_fraction::ParticleCellWeights,
}

struct Smoothed {
    solid: Vec<f64>,
    seen: Vec<Vector3<f64>>,
    exchange: rust_dem::coupling::ExchangeFields,
    iterations: Vec<(String, usize)>,
}

/// The smoothing of one fluid step as the coupling does it; `velocity_solves` times U.
fn smooth_step(operator: &SmoothingOperator, f: &StepFields, velocity_solves: usize) -> Smoothed {
    let (solid, report) = operator
        .smooth_solid_volume(&f.solid_volume)
        .expect("solid fraction");
    let mut iterations = vec![("solid fraction".to_string(), report.iterations)];
    let mut seen = Vec::new();
    for _ in 0..velocity_solves {
        // What balanced_fluid_velocity does with the operator, keeping the iteration count.
        let (smoothed, report) = operator.smooth_vectors(&f.velocity, "U").expect("U");
        iterations.push(("U (3)".to_string(), report.iterations));
        seen = balanced_fluid_velocity(&f.weights, &smoothed, None).expect("seen");
    }
    let exchange = smooth_exchange(operator, &f.exchange).expect("exchange");
    Smoothed {
        solid,
        seen,
        exchange,
        iterations,
    }
}

/// Neumaier's compensated sum, so the integrals compared are not limited by the summation.
fn compensated_sum(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut compensation) = (0.0f64, 0.0f64);
    for value in values {
        let t = sum + value;
        compensation += if sum.abs() >= value.abs() {
            (sum - t) + value
        } else {
            (value - t) + sum
        };
        sum = t;
    }
    sum + compensation
}

fn max_relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

fn main() {
    let (mut mesh_name, mut repeat, mut threads) = ("fine".to_string(), 1usize, 1usize);
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let value = args.next().unwrap_or_else(|| panic!("{arg} needs a value"));
        match arg.as_str() {
            "--mesh" => mesh_name = value,
            "--repeat" => repeat = value.parse().expect("--repeat N"),
            "--threads" => threads = value.parse().expect("--threads N"),
            other => panic!("unknown option {other}; valid: --mesh --repeat --threads"),
        }
    }
    let cells = match mesh_name.as_str() {
        "fine" => [80, 40, 120],
        "coarse" => [40, 20, 60],
        "quick" => [20, 10, 30],
        other => panic!("unknown --mesh {other}; valid: fine, coarse, quick"),
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .expect("thread pool");
    let mesh = box_mesh(&BoxMeshSpec::regular(
        cells,
        Vector3::zeros(),
        Vector3::new(0.2, 0.1, 0.3),
    ))
    .expect("mesh");
    let diameter = 2.7e-3;
    let lambda = 3.0 * diameter;
    let mut random = ChaCha8Rng::seed_from_u64(7);
    let n_beads = 3883;
    let positions: Vec<Vector3<f64>> = (0..n_beads)
        .map(|_| {
            Vector3::new(
                random.gen_range(0.15 + 0.5 * diameter..0.2 - 0.5 * diameter),
                random.gen_range(0.5 * diameter..0.1 - 0.5 * diameter),
                random.gen_range(0.5 * diameter..0.0133),
            )
        })
        .collect();
    let radii = vec![0.5 * diameter; n_beads];
    let locator = CellLocator::new(&mesh);
    let mapping = VoidFractionModel::Divided
        .map(&mesh, &locator, &positions, &radii, &vec![None; n_beads])
        .expect("mapping");
    let velocity: Vec<Vector3<f64>> = mesh
        .cell_centres()
        .iter()
        .map(|c| {
            let (sx, cx) = (std::f64::consts::PI * c.x / 0.2).sin_cos();
            let (sz, cz) = (std::f64::consts::PI * c.z / 0.3).sin_cos();
            let water = if c.z < 0.1 { 1.0 } else { 0.2 };
            0.5 * water * Vector3::new(sx * cz, 0.1 * sx * sz, -cx * sz)
        })
        .collect();
    let beta: Vec<f64> = (0..n_beads)
        .map(|_| 1e-3 * random.gen_range(0.5..1.5))
        .collect();
    let particle_velocities: Vec<Vector3<f64>> = (0..n_beads)
        .map(|_| {
            Vector3::new(
                random.gen_range(-0.1..0.1),
                0.0,
                random.gen_range(-0.1..0.1),
            )
        })
        .collect();
    let exchange =
        assemble_exchange(&mesh, &mapping.weights, &beta, &particle_velocities).expect("exchange");
    let fields = StepFields {
        solid_volume: mapping.solid_volume.clone(),
        velocity,
        exchange,
        weights: mapping.weights.clone(),
    };

    let clock = Instant::now();
    let default = SmoothingOperator::new(&mesh, lambda, FaceWeightScheme::Orthogonal).expect("op");
    let build_seconds = clock.elapsed().as_secs_f64();
    let reference = default
        .clone()
        .with_iterative_solver(IterativeSolver::JacobiCg);
    let dic = default
        .clone()
        .with_iterative_solver(IterativeSolver::DicCg);
    println!(
        "mesh {mesh_name}: {} cells, dx = {:.2} mm, lambda = {:.1} mm, lambda/dx = {:.2}, threads = {threads}, \
         direct solve: {}, multigrid levels: {} (operator built in {build_seconds:.2} s wall)",
        mesh.n_cells(),
        1e3 * 0.2 / cells[0] as f64,
        1e3 * lambda,
        lambda / (0.2 / cells[0] as f64),
        default.is_direct(),
        default.multigrid_levels()
    );

    let mut results = Vec::new();
    let mut costs = Vec::new();
    for (name, operator, velocity_solves) in [
        (
            "reference (Jacobi-CG, field by field, U twice)",
            &reference,
            2,
        ),
        ("DIC-CG, fields together, U once", &dic, 1),
        (
            "default (multigrid-CG, fields together, U once)",
            &default,
            1,
        ),
    ] {
        let (cpu, wall) = (cpu_seconds(), Instant::now());
        let mut smoothed = None;
        for _ in 0..repeat {
            smoothed = Some(smooth_step(operator, &fields, velocity_solves));
        }
        let cpu = (cpu_seconds() - cpu) / repeat as f64;
        let wall = wall.elapsed().as_secs_f64() / repeat as f64;
        let smoothed = smoothed.expect("at least one repeat");
        let iterations: Vec<String> = smoothed
            .iterations
            .iter()
            .map(|(field, count)| format!("{field} {count}"))
            .collect();
        println!(
            "{name}: {cpu:.3} s CPU, {wall:.3} s wall per fluid step; CG iterations: {}, Ksl+KslUs (4) in the exchange",
            iterations.join(", ")
        );
        costs.push((cpu, wall));
        results.push(smoothed);
    }
    let (old, new) = (&results[0], &results[2]);
    let volumes = mesh.cell_volumes();
    let integral = |values: &[f64]| -> f64 { compensated_sum(values.iter().copied()) };
    let ksl_integral =
        |ksl: &[f64]| -> f64 { compensated_sum(ksl.iter().zip(volumes).map(|(k, v)| k * v)) };
    let component =
        |v: &[Vector3<f64>], axis: usize| -> Vec<f64> { v.iter().map(|x| x[axis]).collect() };
    let mut worst: f64 = 0.0;
    worst = worst.max(max_relative_difference(&old.solid, &new.solid));
    worst = worst.max(max_relative_difference(
        &old.exchange.ksl,
        &new.exchange.ksl,
    ));
    for axis in 0..3 {
        worst = worst.max(max_relative_difference(
            &component(&old.exchange.ksl_us, axis),
            &component(&new.exchange.ksl_us, axis),
        ));
        worst = worst.max(max_relative_difference(
            &component(&old.seen, axis),
            &component(&new.seen, axis),
        ));
    }
    let solid_before = integral(&fields.solid_volume);
    let min_fraction = new
        .solid
        .iter()
        .zip(volumes)
        .fold(f64::INFINITY, |m, (s, v)| m.min(s / v));
    println!(
        "largest difference default - reference: {worst:.2e} of the field's largest value (tolerance of both: relative residual {:.0e})",
        rust_dem::coupling::SMOOTHING_TOLERANCE
    );
    println!(
        "solid volume: mapped {solid_before:.9e} m3, smoothed (default) relative change {:.2e}; Ksl integral relative change {:.2e}; smallest smoothed solid fraction {min_fraction:.2e}",
        (integral(&new.solid) - solid_before) / solid_before,
        (ksl_integral(&new.exchange.ksl) - ksl_integral(&fields.exchange.ksl))
            / ksl_integral(&fields.exchange.ksl)
    );
    println!(
        "ratio reference / default: {:.1} (CPU), {:.1} (wall)",
        costs[0].0 / costs[2].0.max(1e-9),
        costs[0].1 / costs[2].1.max(1e-9)
    );
}
