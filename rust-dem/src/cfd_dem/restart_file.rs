//! The restart file of a coupled run, `<time>/dem/restart.bin`: the complete DEM state (see
//! `crate::restart`), the lagged exchange (the beta and velocity correction the fluid's last Ksl,
//! Us and forceDensity were built from, so that a restarted run continues bit for bit) and the
//! coupling settings it was written with (to report what a restart changes).
//!
//! Format (little endian): 16 bytes magic [`CFD_DEM_RESTART_MAGIC`], u32 format version
//! [`CFD_DEM_RESTART_VERSION`], u64 payload length, u32 CRC-32 (IEEE) of the payload, then the
//! payload encoded with bincode 1. A file with another magic, version, length or checksum, or
//! whose lagged exchange does not have one entry per particle, is rejected with a message naming
//! the file.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::coupling::FoamMesh;
use crate::error::DemError;
use crate::restart::{frame_restart, unframe_restart, write_atomically};
use crate::simulation::{DemSettings, Simulation};

use super::cfd_dem_error::{in_dem, CfdDemError, CfdDemResult};
use super::cfd_dem_settings::CfdDemSettings;
use super::coupled_step::CfdDem;
use super::lagged_exchange::{LaggedExchange, LaggedState};

/// Magic bytes at the start of a coupled restart file.
pub const CFD_DEM_RESTART_MAGIC: &[u8; 16] = b"CFDDEM-RESTART\0\0";
/// Version of the coupled restart format written by this build; other versions are rejected.
pub const CFD_DEM_RESTART_VERSION: u32 = 2;

/// The coupling settings a restart file was written with, by name (for messages only).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SettingsRecord {
    coupling: String,
    void_fraction_model: String,
    interpolation: String,
    drag_model: String,
    forces: Vec<String>,
    coarse_graining: f64,
}

impl SettingsRecord {
    fn of(settings: &CfdDemSettings) -> Self {
        Self {
            coupling: settings.mode.name().to_string(),
            void_fraction_model: settings.mapping.void_fraction_model.name().to_string(),
            interpolation: settings.mapping.interpolation.name().to_string(),
            drag_model: settings.drag.name().to_string(),
            forces: settings
                .forces
                .iter()
                .map(|f| f.name().to_string())
                .collect(),
            coarse_graining: settings.coarse_graining,
        }
    }
}

#[derive(Serialize)]
struct StateToWrite<'a> {
    simulation: &'a Simulation,
    lagged: Option<LaggedState>,
    settings: SettingsRecord,
}

#[derive(Deserialize)]
struct StateRead {
    simulation: Simulation,
    lagged: Option<LaggedState>,
    settings: SettingsRecord,
}

/// One setting in which a restart's demProperties differ from the state it restarts.
#[derive(Debug, Clone, PartialEq)]
pub struct RestartDifference {
    /// The demProperties entry, e.g. `dragModel` or `materials.glass.density`.
    pub entry: String,
    /// Its value in the restart file.
    pub in_restart: String,
    /// Its value in demProperties now.
    pub in_properties: String,
    /// True when the demProperties value takes effect; false when the restart state's stays (the
    /// materials, gravity and contact models are part of the DEM state).
    pub properties_used: bool,
}

fn differ(
    found: &mut Vec<RestartDifference>,
    entry: String,
    in_restart: String,
    in_properties: String,
    properties_used: bool,
) {
    if in_restart != in_properties {
        found.push(RestartDifference {
            entry,
            in_restart,
            in_properties,
            properties_used,
        });
    }
}

fn settings_differences(written: &SettingsRecord, now: &SettingsRecord) -> Vec<RestartDifference> {
    let mut found = Vec::new();
    let pairs = [
        ("coupling", &written.coupling, &now.coupling),
        (
            "voidFractionModel",
            &written.void_fraction_model,
            &now.void_fraction_model,
        ),
        ("interpolation", &written.interpolation, &now.interpolation),
        ("dragModel", &written.drag_model, &now.drag_model),
    ];
    for (entry, a, b) in pairs {
        differ(&mut found, entry.into(), a.clone(), b.clone(), true);
    }
    differ(
        &mut found,
        "forces".into(),
        format!("({})", written.forces.join(" ")),
        format!("({})", now.forces.join(" ")),
        true,
    );
    found
}

fn dem_differences(
    restored: &DemSettings,
    requested: &DemSettings,
    material_names: &[String],
) -> Vec<RestartDifference> {
    let mut found = Vec::new();
    let vector = |v: &nalgebra::Vector3<f64>| format!("({} {} {})", v.x, v.y, v.z);
    differ(
        &mut found,
        "gravity (constant/g)".into(),
        vector(&restored.gravity),
        vector(&requested.gravity),
        false,
    );
    for (entry, a, b) in [
        (
            "normalModel",
            &restored.normal_model,
            &requested.normal_model,
        ),
        (
            "tangentialModel",
            &restored.tangential_model,
            &requested.tangential_model,
        ),
        (
            "rollingModel",
            &restored.rolling_model,
            &requested.rolling_model,
        ),
    ] {
        differ(&mut found, entry.into(), a.clone(), b.clone(), false);
    }
    differ(
        &mut found,
        "materials (count)".into(),
        restored.materials.len().to_string(),
        requested.materials.len().to_string(),
        false,
    );
    for (k, (a, b)) in restored
        .materials
        .iter()
        .zip(&requested.materials)
        .enumerate()
    {
        let name = material_names
            .get(k)
            .cloned()
            .unwrap_or_else(|| k.to_string());
        for (field, x, y) in [
            ("density", a.density, b.density),
            ("youngsModulus", a.youngs_modulus, b.youngs_modulus),
            ("poissonRatio", a.poisson_ratio, b.poisson_ratio),
            ("restitution", a.restitution, b.restitution),
            ("friction", a.friction, b.friction),
            ("rollingFriction", a.rolling_friction, b.rolling_friction),
        ] {
            differ(
                &mut found,
                format!("materials.{name}.{field}"),
                x.to_string(),
                y.to_string(),
                false,
            );
        }
    }
    found
}

impl CfdDem {
    /// The restart file content for the current state.
    pub fn to_restart_bytes(&self) -> CfdDemResult<Vec<u8>> {
        let state = StateToWrite {
            simulation: &self.simulation,
            lagged: self.last.as_ref().map(|last| LaggedState {
                beta: last.beta.clone(),
                correction: last.correction.clone(),
            }),
            settings: SettingsRecord::of(&self.settings),
        };
        let payload = bincode::serialize(&state).map_err(|e| {
            CfdDemError::Input(format!("restart state: cannot encode the state: {e}"))
        })?;
        Ok(frame_restart(
            CFD_DEM_RESTART_MAGIC,
            CFD_DEM_RESTART_VERSION,
            &payload,
        ))
    }

    /// Writes the restart file (atomically; the directory must exist).
    pub fn save_restart(&self, path: &Path) -> CfdDemResult<()> {
        write_atomically(path, &self.to_restart_bytes()?).map_err(in_dem("particle restart"))
    }

    /// Rebuilds the coupled state from restart file content (`name`: the file, for messages) on
    /// `mesh` with `settings`. `requested` and `material_names` are the DEM settings and material
    /// names demProperties gives now; the returned list says where they, or `settings`, differ
    /// from the state in the file (the DEM state's materials, gravity and contact models are
    /// kept; the coupling settings of demProperties take effect).
    pub fn from_restart_bytes(
        bytes: &[u8],
        name: &str,
        settings: CfdDemSettings,
        mesh: FoamMesh,
        requested: &DemSettings,
        material_names: &[String],
    ) -> CfdDemResult<(Self, Vec<RestartDifference>)> {
        let fail = |reason: String| CfdDemError::Dem {
            stage: "particle restart".into(),
            source: DemError::Restart {
                path: name.into(),
                reason,
            },
        };
        let payload = unframe_restart(
            bytes,
            CFD_DEM_RESTART_MAGIC,
            CFD_DEM_RESTART_VERSION,
            "demIsoFoam coupled",
            name,
        )
        .map_err(in_dem("particle restart"))?;
        let state: StateRead = bincode::deserialize(payload)
            .map_err(|e| fail(format!("cannot decode the state: {e}")))?;
        let mut simulation = Simulation::from_restart_state(state.simulation);
        let mut differences = settings_differences(&state.settings, &SettingsRecord::of(&settings));
        // The parcels were made for the coarse graining of the state: it stays.
        let mut settings = settings;
        differ(
            &mut differences,
            "coarseGraining".into(),
            state.settings.coarse_graining.to_string(),
            settings.coarse_graining.to_string(),
            false,
        );
        settings.coarse_graining = state.settings.coarse_graining;
        differences.extend(dem_differences(
            simulation.settings(),
            requested,
            material_names,
        ));
        // A check, not physics: the value given now applies (e.g. raised to get past a stop).
        differ(
            &mut differences,
            "overlapLimit".into(),
            simulation.settings().blow_up_overlap.to_string(),
            requested.blow_up_overlap.to_string(),
            true,
        );
        simulation
            .set_overlap_limit(requested.blow_up_overlap)
            .map_err(in_dem("constant/demProperties"))?;
        let mut cfd_dem = Self::new(settings, simulation, mesh)?;
        if let Some(lagged) = state.lagged {
            let n = cfd_dem.particle_count();
            if lagged.beta.len() != n
                || !(lagged.correction.is_empty() || lagged.correction.len() == n)
            {
                return Err(fail(format!(
                    "the lagged exchange holds {} drag coefficients and {} velocity corrections \
                     for {n} particles (expected {n}, and {n} or 0)",
                    lagged.beta.len(),
                    lagged.correction.len()
                )));
            }
            let mapped = cfd_dem.map()?;
            cfd_dem.last = Some(LaggedExchange {
                mapped,
                beta: lagged.beta,
                correction: lagged.correction,
            });
        }
        Ok((cfd_dem, differences))
    }

    /// Reads a restart file written by [`CfdDem::save_restart`]; see [`Self::from_restart_bytes`].
    pub fn load_restart(
        path: &Path,
        settings: CfdDemSettings,
        mesh: FoamMesh,
        requested: &DemSettings,
        material_names: &[String],
    ) -> CfdDemResult<(Self, Vec<RestartDifference>)> {
        let bytes = std::fs::read(path).map_err(|source| CfdDemError::Dem {
            stage: "particle restart".into(),
            source: DemError::Io {
                path: path.display().to_string(),
                source,
            },
        })?;
        Self::from_restart_bytes(
            &bytes,
            &path.display().to_string(),
            settings,
            mesh,
            requested,
            material_names,
        )
    }
}
