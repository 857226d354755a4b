//! The opaque coupling handle behind the bridge: conversions between the bridge's slices and
//! shared structs and rust-dem's [`CfdDem`], which does the coupling step.
//!
//! Without particles (no `particles` section) the exchange fields are the no-particle ones (void
//! fraction untouched, drag and forces zero).

use std::fmt;
use std::path::Path;

use rust_dem::cfd_dem::{CfdDem, ExchangeOutput, FluidFields, StepReport as Report};
use rust_dem::coupling::{vectors_from_flat, FoamMesh, MeshArrays, PatchInfo};

use crate::ffi::{
    CouplingSettings, DragModel, ParticleSetup, ParticleStart, PatchEntry, RestartDifference,
    StepReport, VoidFractionRange,
};
use crate::particle_setup::{dem_settings, new_simulation};
use crate::settings::cfd_dem_settings;

/// An error returned across the bridge; C++ receives its text as `rust::Error::what()`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BridgeError(pub String);

impl fmt::Display for BridgeError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        formatter.write_str(&self.0)
    }
}

impl std::error::Error for BridgeError {}

fn bridge<E: fmt::Display>(context: &str) -> impl Fn(E) -> BridgeError + '_ {
    move |e| BridgeError(format!("{context}: {e}"))
}

/// The coupling state of one run: the settings, the mesh size, and once the mesh and particles
/// have been handed over, the coupled particle side.
pub struct Coupling {
    pub(crate) settings: CouplingSettings,
    pub(crate) n_cells: usize,
    pub(crate) mesh: Option<FoamMesh>,
    pub(crate) cfd_dem: Option<CfdDem>,
}

impl fmt::Debug for Coupling {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        formatter
            .debug_struct("Coupling")
            .field("settings", &self.settings)
            .field("n_cells", &self.n_cells)
            .field("n_particles", &self.n_particles())
            .finish()
    }
}

pub(crate) fn check_length(name: &str, actual: usize, expected: usize) -> Result<(), BridgeError> {
    if actual == expected {
        Ok(())
    } else {
        Err(BridgeError(format!(
            "dem-bridge: field '{name}' has {actual} values, expected {expected} for the mesh the \
             coupling was created with (has the mesh changed?)"
        )))
    }
}

/// Checks `settings` and creates the coupling for a mesh of `n_cells` cells.
pub fn new_coupling(
    settings: &CouplingSettings,
    n_cells: usize,
) -> Result<Box<Coupling>, BridgeError> {
    cfd_dem_settings(settings, DragModel::DiFelice, &[])
        .validate()
        .map_err(|e| BridgeError(format!("constant/demProperties: {e}")))?;
    Ok(Box::new(Coupling {
        settings: settings.clone(),
        n_cells,
        mesh: None,
        cfd_dem: None,
    }))
}

fn to_array(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn to_bridge_report(report: &Report) -> StepReport {
    StepReport {
        particles: report.particles,
        sub_steps: report.sub_steps,
        dem_time_step: report.dem_time_step,
        kinetic_energy: report.kinetic_energy,
        mean_velocity: to_array(&report.mean_velocity),
        max_overlap_ratio: report.max_overlap_ratio,
        drag_on_particles: to_array(&report.drag_on_particles),
        exchange_integral: to_array(&report.exchange_integral),
        wall_force: to_array(&report.wall_force),
        momentum_mismatch: report.momentum_mismatch,
        void_fraction_min: report.void_fraction_min,
        void_fraction_max: report.void_fraction_max,
        moved_volume: report.moved_volume,
        dem_seconds: report.dem_seconds,
        mapping_seconds: report.mapping_seconds,
        smoothing_seconds: report.smoothing_seconds,
    }
}

impl Coupling {
    /// The number of particles currently held (0 until particles are added).
    pub fn n_particles(&self) -> usize {
        self.cfd_dem.as_ref().map_or(0, CfdDem::particle_count)
    }

    /// Fills the exchange fields in place; see the bridge declaration for units and sizes.
    pub fn fill_exchange_fields(
        &mut self,
        voidfraction: &mut [f64],
        ksl: &mut [f64],
        us: &mut [f64],
        force_density: &mut [f64],
    ) -> Result<(), BridgeError> {
        check_length("voidfraction", voidfraction.len(), self.n_cells)?;
        check_length("Ksl", ksl.len(), self.n_cells)?;
        check_length("Us", us.len(), 3 * self.n_cells)?;
        check_length("forceDensity", force_density.len(), 3 * self.n_cells)?;
        // No particles: the void fraction stays the static porous field the solver read.
        ksl.fill(0.0);
        us.fill(0.0);
        force_density.fill(0.0);
        Ok(())
    }

    /// See the bridge declaration. `patches` is a `&Vec` because the C++ side passes a
    /// `rust::Vec` of shared structs.
    #[allow(clippy::ptr_arg)]
    pub fn set_mesh(
        &mut self,
        points: &[f64],
        face_points: &[i32],
        face_offsets: &[i32],
        owner: &[i32],
        neighbour: &[i32],
        cell_centres: &[f64],
        cell_volumes: &[f64],
        face_areas: &[f64],
        face_centres: &[f64],
        patches: &Vec<PatchEntry>,
    ) -> Result<(), BridgeError> {
        check_length("cell volumes", cell_volumes.len(), self.n_cells)?;
        let arrays = MeshArrays {
            points,
            face_points,
            face_offsets,
            owner,
            neighbour,
            cell_centres,
            cell_volumes,
            face_areas,
            face_centres,
        };
        let infos: Vec<PatchInfo> = patches
            .iter()
            .map(|p| PatchInfo {
                name: p.name.clone(),
                start: p.start,
                size: p.size,
                type_name: p.type_name.clone(),
            })
            .collect();
        self.mesh =
            Some(FoamMesh::from_bridge(arrays, &infos).map_err(bridge("dem-bridge: the mesh"))?);
        Ok(())
    }

    /// See the bridge declaration.
    pub fn set_particles(
        &mut self,
        setup: &ParticleSetup,
        case_dir: &str,
        restart_file: &str,
    ) -> Result<ParticleStart, BridgeError> {
        let mesh = self.mesh.clone().ok_or_else(|| {
            BridgeError("dem-bridge: set_particles called before set_mesh".into())
        })?;
        let settings = cfd_dem_settings(&self.settings, setup.drag_model, &setup.forces);
        let restart = Path::new(restart_file);
        let restarted = !restart_file.is_empty() && restart.exists();
        let mut differences = Vec::new();
        let cfd_dem = if restarted {
            let requested = dem_settings(setup)?;
            let names: Vec<String> = setup.materials.iter().map(|m| m.name.clone()).collect();
            let (cfd_dem, found) =
                CfdDem::load_restart(restart, settings, mesh, &requested, &names)
                    .map_err(bridge("dem-bridge"))?;
            differences = found
                .into_iter()
                .map(|d| RestartDifference {
                    entry: d.entry,
                    in_restart: d.in_restart,
                    in_properties: d.in_properties,
                    properties_used: d.properties_used,
                })
                .collect();
            cfd_dem
        } else {
            let simulation = new_simulation(
                setup,
                &mesh,
                Path::new(case_dir),
                self.settings.coarse_graining,
            )?;
            let cfd_dem = CfdDem::new(settings, simulation, mesh)
                .map_err(bridge("constant/demProperties"))?;
            let outside = cfd_dem
                .particles_outside_mesh()
                .map_err(bridge("constant/demProperties"))?;
            if let Some(&first) = outside.first() {
                let p = cfd_dem.simulation().particles().position[first];
                return Err(BridgeError(format!(
                    "constant/demProperties: {} particle(s) of the initial fills lie outside the \
                     mesh; the first, particle {first}, at ({} {} {}) m: place the fills inside \
                     the mesh (check the box, or the coordinates of the particle file, in m)",
                    outside.len(),
                    p.x,
                    p.y,
                    p.z
                )));
            }
            cfd_dem
        };
        self.cfd_dem = Some(cfd_dem);
        Ok(ParticleStart {
            restarted,
            differences,
        })
    }

    /// See the bridge declaration.
    pub fn initial_void_fraction(
        &mut self,
        voidfraction: &mut [f64],
    ) -> Result<VoidFractionRange, BridgeError> {
        check_length("voidfraction", voidfraction.len(), self.n_cells)?;
        let Some(cfd_dem) = self.cfd_dem.as_ref() else {
            return Ok(VoidFractionRange { min: 1.0, max: 1.0 });
        };
        let mapped = cfd_dem
            .initial_void_fraction(voidfraction)
            .map_err(bridge("dem-bridge"))?;
        let (min, max) = mapped
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &e| {
                (lo.min(e), hi.max(e))
            });
        Ok(VoidFractionRange { min, max })
    }

    /// See the bridge declaration.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        dt_fluid: f64,
        u: &[f64],
        u_points: &[f64],
        grad_p: &[f64],
        div_tau: &[f64],
        rho: &[f64],
        mu: &[f64],
        voidfraction: &mut [f64],
        ksl: &mut [f64],
        us: &mut [f64],
        force_density: &mut [f64],
    ) -> Result<StepReport, BridgeError> {
        let Some(cfd_dem) = self.cfd_dem.as_mut() else {
            self.fill_exchange_fields(voidfraction, ksl, us, force_density)?;
            return Ok(to_bridge_report(&Report::without_particles()));
        };
        let velocity = vectors_from_flat("U", u).map_err(bridge("dem-bridge"))?;
        let point_velocity =
            vectors_from_flat("U at points", u_points).map_err(bridge("dem-bridge"))?;
        let pressure_gradient =
            vectors_from_flat("grad(p)", grad_p).map_err(bridge("dem-bridge"))?;
        let stress_divergence =
            vectors_from_flat("div(tau)", div_tau).map_err(bridge("dem-bridge"))?;
        let fluid = FluidFields {
            velocity: &velocity,
            point_velocity: &point_velocity,
            pressure_gradient: &pressure_gradient,
            stress_divergence: &stress_divergence,
            density: rho,
            viscosity: mu,
        };
        let mut out = ExchangeOutput {
            void_fraction: voidfraction,
            ksl,
            us,
            force_density,
        };
        let report = cfd_dem
            .step(dt_fluid, &fluid, &mut out)
            .map_err(bridge("dem-bridge"))?;
        Ok(to_bridge_report(&report))
    }

    /// See the bridge declaration.
    pub fn write_output(
        &mut self,
        time: f64,
        series_dir: &str,
        restart_file: &str,
    ) -> Result<(), BridgeError> {
        let Some(cfd_dem) = self.cfd_dem.as_ref() else {
            return Ok(());
        };
        if !series_dir.is_empty() {
            cfd_dem
                .write_frame(time, Path::new(series_dir))
                .map_err(bridge("dem-bridge"))?;
        }
        if restart_file.is_empty() {
            return Ok(());
        }
        let restart = Path::new(restart_file);
        if let Some(directory) = restart.parent() {
            std::fs::create_dir_all(directory).map_err(bridge(restart_file))?;
        }
        cfd_dem.save_restart(restart).map_err(bridge("dem-bridge"))
    }

    /// See the bridge declaration.
    pub fn setting_advice(&self) -> Vec<String> {
        self.cfd_dem
            .as_ref()
            .map_or_else(Vec::new, |c| c.setting_advice())
    }

    /// The particle count and the Rayleigh time, for the start-up log.
    pub fn describe(&self) -> String {
        self.cfd_dem.as_ref().map_or_else(
            || "    particles            none\n".to_string(),
            |c| {
                format!(
                    "    particles            {}\n    Rayleigh time        {:.4e} s\n",
                    c.particle_count(),
                    c.simulation().rayleigh_time()
                )
            },
        )
    }
}

/// The bridge's crate name and version, e.g. "dem-bridge 0.1.0".
pub fn version() -> String {
    format!("{} {}", env!("CARGO_PKG_NAME"), env!("CARGO_PKG_VERSION"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::{
        FillEntry, FillMethod, FluidForce, Interpolation, MaterialEntry, NormalModel, RollingModel,
        SmoothingType, TangentialModel, WallEntry,
    };
    use crate::settings::{default_overlap_limits, default_settings};
    use nalgebra::Vector3;
    use rust_dem::coupling::mesh_builder::{box_mesh, BoxMeshSpec};

    fn settings(mode: crate::ffi::CouplingMode) -> CouplingSettings {
        CouplingSettings {
            coupling_mode: mode,
            interpolation: Interpolation::MappingWeights,
            ..default_settings()
        }
    }

    fn setup(material: &str) -> ParticleSetup {
        ParticleSetup {
            materials: vec![MaterialEntry {
                name: "glass".into(),
                density: 2500.0,
                youngs_modulus: 5e6,
                poisson_ratio: 0.25,
                restitution: 0.9,
                friction: 0.3,
                rolling_friction: 0.0,
            }],
            fills: vec![FillEntry {
                name: "bed".into(),
                method: FillMethod::Lattice,
                box_min: [0.0005; 3],
                box_max: [0.0195, 0.0095, 0.0195],
                diameter: 0.002,
                min_diameter: 0.0,
                max_diameter: 0.0,
                count: 0,
                seed: 1,
                file: String::new(),
                material: material.into(),
                velocity: [0.0; 3],
            }],
            walls: ["xMin", "xMax", "yMin", "yMax", "zMin", "zMax"]
                .iter()
                .map(|p| WallEntry {
                    patch: (*p).into(),
                    material: String::new(),
                    velocity: [0.0; 3],
                })
                .collect(),
            gravity: [0.0, -9.81, 0.0],
            normal_model: NormalModel::Hertz,
            tangential_model: TangentialModel::Mindlin,
            rolling_model: RollingModel::None,
            drag_model: DragModel::DiFelice,
            forces: vec![FluidForce::PressureGradient, FluidForce::ViscousStress],
            overlap: default_overlap_limits(),
        }
    }

    /// A 4 x 4 x 4 box of 5 mm cells handed over as the solver does.
    fn coupling_on_box() -> Box<Coupling> {
        let mesh = box_mesh(&BoxMeshSpec::regular(
            [4, 4, 4],
            Vector3::zeros(),
            Vector3::repeat(0.02),
        ))
        .expect("box mesh");
        let flat =
            |v: &[Vector3<f64>]| v.iter().flat_map(|p| [p.x, p.y, p.z]).collect::<Vec<f64>>();
        let mut face_points = Vec::new();
        let mut face_offsets = vec![0i32];
        for face in 0..mesh.n_faces() {
            face_points.extend(mesh.face(face).iter().map(|&p| p as i32));
            face_offsets.push(face_points.len() as i32);
        }
        let patches: Vec<PatchEntry> = mesh
            .patches()
            .iter()
            .map(|p| PatchEntry {
                name: p.name.clone(),
                start: p.start,
                size: p.size,
                type_name: "wall".into(),
            })
            .collect();
        let labels = |v: &[usize]| v.iter().map(|&c| c as i32).collect::<Vec<_>>();
        let mut coupling =
            new_coupling(&settings(crate::ffi::CouplingMode::TwoWay), mesh.n_cells())
                .expect("settings");
        coupling
            .set_mesh(
                &flat(mesh.points()),
                &face_points,
                &face_offsets,
                &labels(mesh.owner()),
                &labels(mesh.neighbour()),
                &flat(mesh.cell_centres()),
                mesh.cell_volumes(),
                &flat(mesh.face_areas()),
                &flat(mesh.face_centres()),
                &patches,
            )
            .expect("mesh");
        coupling
    }

    #[test]
    fn no_particles_keeps_void_fraction_and_zeroes_the_rest() {
        // Reference: API.md, with no particles the exchange fields are zero and voidfraction is
        // the static field.
        let mut coupling =
            new_coupling(&settings(crate::ffi::CouplingMode::Off), 2).expect("valid settings");
        let mut voidfraction = [0.45, 1.0];
        let mut ksl = [7.0, -1.0];
        let mut us = [1.0; 6];
        let mut force_density = [2.0; 6];
        coupling
            .fill_exchange_fields(&mut voidfraction, &mut ksl, &mut us, &mut force_density)
            .expect("matching sizes");
        assert_eq!(voidfraction, [0.45, 1.0]);
        assert_eq!(ksl, [0.0; 2]);
        assert_eq!(us, [0.0; 6]);
        assert_eq!(force_density, [0.0; 6]);
        assert_eq!(coupling.n_particles(), 0);
        let error = coupling
            .fill_exchange_fields(&mut [1.0; 2], &mut [0.0; 2], &mut [0.0; 3], &mut [0.0; 6])
            .expect_err("Us has 3 values for 2 cells");
        assert!(error.0.contains("'Us' has 3 values, expected 6"), "{error}");
    }

    #[test]
    fn out_of_range_settings_name_the_file_and_entry() {
        let mut bad = settings(crate::ffi::CouplingMode::TwoWay);
        bad.smoothing_type = SmoothingType::Diffusion;
        bad.smoothing_length = 0.0;
        let error = new_coupling(&bad, 1).expect_err("diffusion without a length");
        assert_eq!(
            error.0,
            "constant/demProperties: entry 'smoothing.length' is 0; valid range: > 0 m for \
             smoothing type diffusion"
        );
    }

    #[test]
    fn bad_names_are_errors_listing_the_choices() {
        let mut coupling = coupling_on_box();
        let error = coupling
            .set_particles(&setup("steel"), ".", "")
            .expect_err("unknown material");
        assert!(
            error
                .0
                .contains("'steel'; valid choices (materials): glass"),
            "{error}"
        );
        let mut bad_wall = setup("glass");
        bad_wall.walls[0].patch = "lid".into();
        let error = coupling
            .set_particles(&bad_wall, ".", "")
            .expect_err("unknown patch");
        assert!(
            error
                .0
                .contains("'lid'; valid choices (mesh patches): xMin"),
            "{error}"
        );
    }

    #[test]
    fn write_output_skips_the_part_whose_path_is_empty() {
        // demIsoFoam writes the VTP series at the particle output times and the restart state at
        // the fluid's write times; an empty path leaves that part out.
        let mut coupling = coupling_on_box();
        let start = coupling
            .set_particles(&setup("glass"), ".", "")
            .expect("particles");
        assert!(!start.restarted && start.differences.is_empty());
        assert_eq!(coupling.n_particles(), 9 * 4 * 9);
        let directory =
            std::env::temp_dir().join(format!("dem-bridge-write-output-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&directory);
        let series = directory.join("particles");
        let restart = directory.join("0.1").join("dem").join("restart.bin");
        let (series_str, restart_str) = (
            series.to_string_lossy().to_string(),
            restart.to_string_lossy().to_string(),
        );

        coupling
            .write_output(0.0, &series_str, "")
            .expect("series only");
        assert!(series.join("particles_000000.vtp").is_file());
        assert!(!restart.exists(), "no restart state without a restart path");

        coupling
            .write_output(0.1, "", &restart_str)
            .expect("restart only");
        assert!(restart.is_file());
        assert!(
            !series.join("particles_000001.vtp").exists(),
            "no VTP without a series path"
        );

        coupling
            .write_output(0.2, &series_str, &restart_str)
            .expect("both");
        assert!(series.join("particles_000001.vtp").is_file());
        let index =
            std::fs::read_to_string(series.join("particles.vtp.series")).expect("series index");
        assert_eq!(index.matches("\"name\"").count(), 2, "{index}");

        // The restart file brings the same particles back
        let mut again = coupling_on_box();
        let start = again
            .set_particles(&setup("glass"), ".", &restart_str)
            .expect("restart");
        assert!(start.restarted && start.differences.is_empty());
        assert_eq!(again.n_particles(), coupling.n_particles());
        let _ = std::fs::remove_dir_all(&directory);
    }
}
