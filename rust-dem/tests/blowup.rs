//! Instability and bad input stop with a specific error: a blow-up names the particle, the step and the likely cause; every invalid input
//! names the particle or the entry and says what is valid.

use nalgebra::Vector3;
use rust_dem::contact::Material;
use rust_dem::error::DemError;
use rust_dem::init::InitialParticle;
use rust_dem::simulation::{DemSettings, Simulation};
use rust_dem::walls::{Plane, Walls};

fn glass() -> Material {
    Material {
        density: 2500.0,
        youngs_modulus: 1.0e7,
        poisson_ratio: 0.3,
        restitution: 0.5,
        friction: 0.5,
        rolling_friction: 0.0,
    }
}

fn settings() -> DemSettings {
    DemSettings {
        materials: vec![glass()],
        ..DemSettings::default()
    }
}

fn floor() -> Walls {
    let z = Vector3::zeros();
    Walls {
        planes: vec![Plane::new(z, Vector3::z(), z, 0).unwrap()],
        meshes: vec![],
    }
}

/// A touching 6 x 6 x 6 cubic stack of 2 mm spheres resting on the floor.
fn stack() -> Vec<InitialParticle> {
    let mut particles = Vec::new();
    for k in 0..6 {
        for j in 0..6 {
            for i in 0..6 {
                particles.push(InitialParticle::at_rest(
                    Vector3::new(i as f64, j as f64, k as f64 + 0.5) * 2.0e-3,
                    1.0e-3,
                ));
            }
        }
    }
    particles
}

#[test]
fn huge_time_step_stops_with_particle_step_and_cause() {
    let mut simulation = Simulation::new(settings(), &stack(), floor()).unwrap();
    // 30 Rayleigh times per step: the contacts explode within a few steps.
    simulation
        .set_time_step(30.0 * simulation.rayleigh_time())
        .unwrap();
    let error = simulation.run(1000).unwrap_err();
    let text = error.to_string();
    match error {
        DemError::BlowUp {
            step,
            id,
            ref cause,
            ..
        } => {
            assert!((1..1000).contains(&step), "step {step}");
            assert!((id as usize) < 216);
            assert!(
                text.contains(&format!("step {step}")) && text.contains(&format!("particle {id}")),
                "{text}"
            );
            assert!(cause.contains("time step too large"), "{text}");
            assert_eq!(simulation.step_count(), step);
        }
        other => panic!("expected a blow-up, got {other}"),
    }
    // At the default step the same stack is stable (overlaps stay far below 10 %).
    let mut stable = Simulation::new(settings(), &stack(), floor()).unwrap();
    stable.run(2000).unwrap();
    assert!(
        stable.max_overlap_ratio() < 0.02,
        "{}",
        stable.max_overlap_ratio()
    );
}

#[test]
fn fast_wall_stops_naming_the_wall() {
    let z = Vector3::zeros();
    // A piston at 3 mm above the floor, driven down at 20 m/s onto one particle.
    let walls = Walls {
        planes: vec![
            Plane::new(z, Vector3::z(), z, 0).unwrap(),
            Plane::new(
                Vector3::new(0.0, 0.0, 3.2e-3),
                -Vector3::z(),
                Vector3::new(0.0, 0.0, -20.0),
                0,
            )
            .unwrap(),
        ],
        meshes: vec![],
    };
    let particles = [InitialParticle::at_rest(
        Vector3::new(0.0, 0.0, 1.05e-3),
        1.0e-3,
    )];
    let mut simulation = Simulation::new(settings(), &particles, walls).unwrap();
    let text = simulation.run(100_000).unwrap_err().to_string();
    assert!(
        text.contains("particle 0")
            && text.contains("walls moving too fast")
            && text.contains("wall 1"),
        "{text}"
    );
}

#[test]
fn non_finite_external_force_is_reported() {
    let mut simulation = Simulation::new(settings(), &stack(), floor()).unwrap();
    simulation.particles_mut().enable_external_forces();
    let index = simulation.particles().index_of(17).unwrap();
    simulation.particles_mut().external_force[index] = Vector3::new(f64::NAN, 0.0, 0.0);
    // The external force enters the force evaluation of this step and its final half kick.
    let text = simulation.step().unwrap_err().to_string();
    assert!(
        text.contains("particle 17") && text.contains("not finite") && text.contains("external"),
        "{text}"
    );
}

fn expect_entry(mutate: fn(&mut Material), entry: &str) {
    let mut s = settings();
    mutate(&mut s.materials[0]);
    let error = Simulation::new(s, &stack(), floor()).unwrap_err();
    match &error {
        DemError::InvalidEntry {
            entry: e, valid, ..
        } => {
            assert_eq!(e, entry);
            assert!(!valid.is_empty());
        }
        other => panic!("expected InvalidEntry for {entry}, got {other}"),
    }
}

#[test]
fn bad_materials_name_the_entry() {
    expect_entry(|m| m.density = 0.0, "materials[0].density");
    expect_entry(|m| m.youngs_modulus = -1.0, "materials[0].youngs_modulus");
    expect_entry(|m| m.poisson_ratio = 0.5, "materials[0].poisson_ratio");
    expect_entry(|m| m.poisson_ratio = -1.2, "materials[0].poisson_ratio");
    expect_entry(|m| m.restitution = 0.0, "materials[0].restitution");
    expect_entry(|m| m.restitution = 1.5, "materials[0].restitution");
    expect_entry(|m| m.friction = -0.1, "materials[0].friction");
}

#[test]
fn bad_particles_name_the_particle() {
    let mut particles = stack();
    particles[7].radius = 0.0;
    match Simulation::new(settings(), &particles, floor()).unwrap_err() {
        DemError::InvalidParticle { id, entry, .. } => {
            assert_eq!((id, entry.as_str()), (7, "diameter"))
        }
        other => panic!("{other}"),
    }
    let mut particles = stack();
    particles[3].material = 4;
    match Simulation::new(settings(), &particles, floor()).unwrap_err() {
        DemError::InvalidParticle {
            id, entry, valid, ..
        } => {
            assert_eq!((id, entry.as_str()), (3, "material"));
            assert!(valid.contains("below 1"));
        }
        other => panic!("{other}"),
    }
}

#[test]
fn initial_overlap_names_both_particles() {
    let mut particles = stack();
    // Particle 1 sits next to particle 0 along x; push it 5 % of a diameter into particle 0.
    particles[1].position.x -= 0.1e-3;
    match Simulation::new(settings(), &particles, floor()).unwrap_err() {
        DemError::InitialOverlap {
            id_a,
            id_b,
            overlap,
            ratio,
            ..
        } => {
            assert_eq!((id_a, id_b), (0, 1));
            assert!((overlap - 0.1e-3).abs() < 1e-12 && (ratio - 0.05).abs() < 1e-9);
        }
        other => panic!("{other}"),
    }
    // Below the tolerance (default 1e-3 of the diameter) is accepted.
    let mut particles = stack();
    particles[1].position.x -= 1.0e-6;
    assert!(Simulation::new(settings(), &particles, floor()).is_ok());
}

#[test]
fn particle_outside_the_walls_names_particle_and_wall() {
    let mut particles = stack();
    particles[5].position.z = -0.5e-3;
    let text = Simulation::new(settings(), &particles, floor())
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("particle 5") && text.contains("wall 0"),
        "{text}"
    );
    let mut particles = stack();
    particles[9].position.z = 0.9e-3; // centre above the floor, but 5 % of d inside it
    match Simulation::new(settings(), &particles, floor()).unwrap_err() {
        DemError::OutsideWall { id, ratio, .. } => assert!(id == 9 && (ratio - 0.05).abs() < 1e-9),
        other => panic!("{other}"),
    }
}

#[test]
fn unknown_model_lists_the_choices() {
    let mut s = settings();
    s.rolling_model = "viscous".into();
    let text = Simulation::new(s, &stack(), floor())
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("viscous") && text.contains("constantTorque") && text.contains("epsd"),
        "{text}"
    );
    let mut s = settings();
    s.blow_up_overlap = 0.0;
    let text = Simulation::new(s, &stack(), floor())
        .unwrap_err()
        .to_string();
    assert!(text.contains("blow_up_overlap"), "{text}");
}

/// Two 2 mm beads of E = 3 MPa (cases/fluidizedBed's modulus) meeting head-on at `speed`.
fn head_on(youngs_modulus: f64, speed: f64) -> Simulation {
    let soft = Material {
        youngs_modulus,
        ..glass()
    };
    let settings = DemSettings {
        materials: vec![soft],
        gravity: Vector3::zeros(),
        ..DemSettings::default()
    };
    let half = Vector3::new(0.5 * speed, 0.0, 0.0);
    let particles = [
        InitialParticle {
            velocity: half,
            ..InitialParticle::at_rest(Vector3::new(-1.05e-3, 0.0, 0.0), 1.0e-3)
        },
        InitialParticle {
            velocity: -half,
            ..InitialParticle::at_rest(Vector3::new(1.05e-3, 0.0, 0.0), 1.0e-3)
        },
    ];
    Simulation::new(settings, &particles, Walls::default()).unwrap()
}

/// The number before " Pa" that follows `after` in `text`.
fn pascals_after(text: &str, after: &str) -> f64 {
    let rest = &text[text
        .find(after)
        .unwrap_or_else(|| panic!("no '{after}' in {text}"))
        + after.len()..];
    rest[..rest.find(" Pa").unwrap()].trim().parse().unwrap()
}

#[test]
fn too_soft_for_the_speed_names_the_modulus_that_holds() {
    // Reference: Hertz theory. At E = 3 MPa a head-on impact of 2 mm beads at 4 m/s overlaps
    // (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) = 0.17 of the diameter elastically, above the limit
    // 0.1, whatever the time step: the message must say so, and the modulus it names must hold.
    let steps = 20_000;
    let mut soft = head_on(3e6, 4.0);
    // A step that resolves the collision (about 35 steps): the overlap is the law's own.
    soft.set_time_step(0.05 * soft.rayleigh_time()).unwrap();
    let text = soft.run(steps).unwrap_err().to_string();
    assert!(
        text.contains("too soft for its speed") && text.contains("youngsModulus"),
        "{text}"
    );
    assert!(
        text.contains("overlapLimit") && text.contains("does not help"),
        "{text}"
    );
    // Half the step stops the same way: the cause is not the step.
    let mut halved = head_on(3e6, 4.0);
    halved.set_time_step(0.5 * halved.time_step()).unwrap();
    let halved_text = halved.run(2 * steps).unwrap_err().to_string();
    assert!(
        halved_text.contains("too soft for its speed"),
        "{halved_text}"
    );
    // The named modulus: below the elastic Hertz requirement for 4 m/s (E* = E / (2 (1 - nu^2))
    // for two equal beads, m* = m / 2, R* = r / 2, largest overlap 0.1 d), as the dashpot takes
    // energy on the way in; and it must be the modulus that holds: 10 % stiffer keeps the
    // impact below the limit all the way, 10 % softer does not.
    let named = pascals_after(&text, "times, to");
    let (radius, nu) = (1.0e-3f64, glass().poisson_ratio);
    let mass = glass().density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let limit_overlap = 0.1 * 2.0 * radius;
    let effective =
        15.0 * (mass / 2.0) * 16.0 / (16.0 * (radius / 2.0).sqrt() * limit_overlap.powf(2.5));
    let elastic = effective * 2.0 * (1.0 - nu * nu);
    assert!(
        named < elastic && named > 0.3 * elastic,
        "named {named:e} Pa, elastic {elastic:e} Pa"
    );
    let largest = |youngs_modulus: f64| {
        let mut run = head_on(youngs_modulus, 4.0);
        run.set_time_step(0.05 * run.rayleigh_time()).unwrap();
        let mut largest = 0.0f64;
        for _ in 0..steps {
            if run.run(1).is_err() {
                return f64::INFINITY;
            }
            largest = largest.max(run.max_overlap_ratio());
        }
        largest
    };
    let stiffer = largest(1.1 * named);
    assert!(
        stiffer < 0.1 && stiffer > 0.08,
        "largest overlap {stiffer} at 1.1 x {named:e} Pa"
    );
    let softer = largest(0.9 * named);
    assert!(
        softer > 0.1,
        "largest overlap {softer} at 0.9 x {named:e} Pa"
    );
}
