//! Turns the particle part of demProperties (already parsed by the solver) and the mesh's wall
//! patches into a rust-dem [`Simulation`]: materials by name, fills, particle walls.

use std::path::Path;

use nalgebra::Vector3;
use rust_dem::contact::Material;
use rust_dem::coupling::FoamMesh;
use rust_dem::init::{
    lattice_fill, random_fill, read_particle_file, AxisBox, InitialParticle, Lattice, LatticeFill,
    ParticleFileOptions, RandomFill, SizeDistribution,
};
use rust_dem::simulation::{DemSettings, Simulation};
use rust_dem::walls::{TriangleMesh, Walls};

use crate::coupling::BridgeError;
use crate::ffi::{FillEntry, FillMethod, ParticleSetup};
use crate::settings::{normal_model_name, rolling_model_name, tangential_model_name};

fn error(message: String) -> BridgeError {
    BridgeError(format!("constant/demProperties: {message}"))
}

fn vector(values: [f64; 3]) -> Vector3<f64> {
    Vector3::new(values[0], values[1], values[2])
}

/// The index of material `name` ("" = the first one); an unknown name lists the valid ones.
fn material_index(setup: &ParticleSetup, entry: &str, name: &str) -> Result<u16, BridgeError> {
    if name.is_empty() {
        return Ok(0);
    }
    setup
        .materials
        .iter()
        .position(|m| m.name == name)
        .map(|i| i as u16)
        .ok_or_else(|| {
            let valid: Vec<&str> = setup.materials.iter().map(|m| m.name.as_str()).collect();
            error(format!(
                "entry '{entry}' is '{name}'; valid choices (materials): {}",
                valid.join(", ")
            ))
        })
}

/// The DEM settings of `setup` (model names and materials are checked by rust-dem).
pub fn dem_settings(setup: &ParticleSetup) -> Result<DemSettings, BridgeError> {
    if setup.materials.is_empty() {
        return Err(error(
            "section 'materials' is missing or empty; it needs at least one material \
             { density; youngsModulus; poissonRatio; restitution; friction; }"
                .into(),
        ));
    }
    let mut materials = Vec::with_capacity(setup.materials.len());
    for entry in &setup.materials {
        let material = Material {
            density: entry.density,
            youngs_modulus: entry.youngs_modulus,
            poisson_ratio: entry.poisson_ratio,
            restitution: entry.restitution,
            friction: entry.friction,
            rolling_friction: entry.rolling_friction,
        };
        material
            .validate(&format!("materials.{}", entry.name))
            .map_err(|e| error(e.to_string()))?;
        materials.push(material);
    }
    Ok(DemSettings {
        gravity: vector(setup.gravity),
        normal_model: normal_model_name(setup.normal_model).into(),
        tangential_model: tangential_model_name(setup.tangential_model).into(),
        rolling_model: rolling_model_name(setup.rolling_model).into(),
        materials,
        initial_overlap_tolerance: setup.overlap.initial_tolerance,
        blow_up_overlap: setup.overlap.limit,
        ..DemSettings::default()
    })
}

/// The fill's diameters times `scale` (the coarse graining k: parcels of k real diameters).
fn sizes(fill: &FillEntry, scale: f64) -> Result<SizeDistribution, BridgeError> {
    if fill.max_diameter > 0.0 {
        Ok(SizeDistribution::Uniform {
            min_diameter: scale * fill.min_diameter,
            max_diameter: scale * fill.max_diameter,
        })
    } else if fill.diameter > 0.0 {
        Ok(SizeDistribution::Monodisperse {
            diameter: scale * fill.diameter,
        })
    } else {
        Err(error(format!(
            "particles.{}: needs 'diameter <m>;' or 'distribution {{ type uniform; min <m>; max <m>; }}'",
            fill.name
        )))
    }
}

/// The initial particles of one fill, as parcels of `coarse_graining` times the real diameters
/// (a particle file's lines are parcel centres with real diameters).
fn fill_particles(
    setup: &ParticleSetup,
    fill: &FillEntry,
    case_dir: &Path,
    coarse_graining: f64,
) -> Result<Vec<InitialParticle>, BridgeError> {
    let material = material_index(
        setup,
        &format!("particles.{}.material", fill.name),
        &fill.material,
    )?;
    let context = |e: rust_dem::error::DemError| error(format!("particles.{}: {e}", fill.name));
    let region = || AxisBox::new(vector(fill.box_min), vector(fill.box_max)).map_err(context);
    let mut particles = match fill.method {
        FillMethod::Lattice => {
            let diameter = match sizes(fill, coarse_graining)? {
                SizeDistribution::Monodisperse { diameter } => diameter,
                _ => {
                    return Err(error(format!(
                        "particles.{}: a lattice fill needs one 'diameter'",
                        fill.name
                    )))
                }
            };
            let mut lattice = LatticeFill::touching(Lattice::SimpleCubic, diameter);
            // A small gap keeps neighbours out of contact at the start (no initial overlap).
            lattice.spacing = 1.001 * diameter;
            lattice.material = material;
            lattice.velocity = vector(fill.velocity);
            lattice.max_count = if fill.count > 0 {
                Some(fill.count)
            } else {
                None
            };
            lattice_fill(&region()?, &lattice).map_err(context)?
        }
        FillMethod::Random => {
            let mut random = RandomFill::new(fill.count, sizes(fill, coarse_graining)?, fill.seed);
            random.material = material;
            random.velocity = vector(fill.velocity);
            random_fill(&region()?, &random).map_err(context)?
        }
        FillMethod::File => {
            let path = case_dir.join(&fill.file);
            let options = ParticleFileOptions {
                sizes: sizes(fill, 1.0).ok(),
                seed: fill.seed,
                material,
            };
            let mut read = read_particle_file(&path, &options).map_err(context)?;
            for particle in &mut read {
                particle.radius *= coarse_graining;
            }
            read
        }
        _ => {
            return Err(error(format!(
                "particles.{}: fill type {} is not one of {}",
                fill.name,
                fill.method.repr,
                crate::settings::FILL_METHODS.join(", ")
            )))
        }
    };
    for particle in &mut particles {
        particle.material = material;
    }
    Ok(particles)
}

/// The particle walls: one triangle mesh per listed patch, fan-triangulated from its faces.
pub fn particle_walls(setup: &ParticleSetup, mesh: &FoamMesh) -> Result<Walls, BridgeError> {
    let mut walls = Walls::default();
    for wall in &setup.walls {
        let patch = mesh
            .patches()
            .iter()
            .find(|p| p.name == wall.patch)
            .ok_or_else(|| {
                let valid: Vec<&str> = mesh.patches().iter().map(|p| p.name.as_str()).collect();
                error(format!(
                    "entry 'particleWalls' names patch '{}'; valid choices (mesh patches): {}",
                    wall.patch,
                    valid.join(", ")
                ))
            })?;
        if patch.size == 0 {
            continue;
        }
        let material = material_index(
            setup,
            &format!("wall {} material", wall.patch),
            &wall.material,
        )?;
        let faces: Vec<Vec<u32>> = (patch.start..patch.start + patch.size)
            .map(|face| mesh.face(face).iter().map(|&p| p as u32).collect())
            .collect();
        let triangles = TriangleMesh::from_polygons(
            mesh.points().to_vec(),
            &faces,
            vector(wall.velocity),
            material,
        )
        .map_err(|e| error(format!("particle wall patch '{}': {e}", wall.patch)))?;
        walls.meshes.push(triangles);
    }
    Ok(walls)
}

/// A new simulation from the fills of `setup`.
pub fn new_simulation(
    setup: &ParticleSetup,
    mesh: &FoamMesh,
    case_dir: &Path,
    coarse_graining: f64,
) -> Result<Simulation, BridgeError> {
    let settings = dem_settings(setup)?;
    let mut particles = Vec::new();
    for fill in &setup.fills {
        particles.extend(fill_particles(setup, fill, case_dir, coarse_graining)?);
    }
    let walls = particle_walls(setup, mesh)?;
    Simulation::new(settings, &particles, walls).map_err(|e| error(e.to_string()))
}
