//! Steps 2 and 3 of a fluid time step (docs/ARCHITECTURE.md section 6) in one place: map the particles,
//! smooth, bound eps, and build the exchange fields and the fluid velocity the particles see.
//!
//! [`MeshCoupling`] owns the mesh copy, its locator and the assembled smoothing matrix, built once
//! (again only if the mesh changes). The bridge calls it with plain slices each coupling step.
//! Order of operations: mapping (weights w_ij, solid volume) -> smoothing of the solid fraction
//! -> bounding to [eps_min, 1] with volume redistribution -> Ksl, KslUs from beta and the same
//! weights -> smoothing of Ksl and KslUs. The fluid velocity handed to the drag is
//! `balanced_fluid_velocity` (mapping weights, smoothed alike), so the drag on the particles and
//! the exchange term balance to round-off; [`MeshCoupling::momentum_balance`] checks it. With
//! another `interpolation` the particles see it through a lagged correction whose reaction the
//! fluid gets explicitly, and the balance still holds (see `exchange`).

use nalgebra::Vector3;

use super::cell_point::cell_point_interpolate;
use super::coupling_error::CouplingError;
use super::coupling_error::CouplingResult;
use super::exchange::{
    add_explicit_drag, assemble_exchange, balanced_fluid_velocity, momentum_balance,
    smooth_exchange, ExchangeFields, MomentumBalance,
};
use super::interpolate::{interpolate, InterpolationScheme};
use super::locate::CellLocator;
use super::mesh::FoamMesh;
use super::smoothing::{FaceWeightScheme, Smoothing, SmoothingOperator};
use super::void_fraction::{
    bound_solid_volume, void_fraction_from_solid, BoundingReport, MappingResult, VoidFractionModel,
};

/// Coupling settings (the mapping part of demProperties).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouplingSettings {
    /// `voidFractionModel` (default `divided`).
    pub void_fraction_model: VoidFractionModel,
    /// `smoothing` (default diffusion with lambda = 3 d_p).
    pub smoothing: Smoothing,
    /// `voidFractionMin` eps_min (dimensionless, default 0.3 is typical; must be in [0, 1)).
    pub void_fraction_min: f64,
    /// Face weights of the smoothing Laplacian (default `Orthogonal`, |S_f|/|d_f|).
    pub face_weights: FaceWeightScheme,
    /// `interpolation`: the fluid velocity the drag sees (default `MappingWeights`).
    pub interpolation: InterpolationScheme,
}

/// The void fraction of one coupling step.
#[derive(Debug, Clone, PartialEq)]
pub struct MappedParticles {
    /// Weights, centre cells (hints for the next step) and the unbounded solid volume.
    pub mapping: MappingResult,
    /// Bounded (and smoothed, if on) void fraction per cell, `voidfraction`.
    pub void_fraction: Vec<f64>,
    /// What bounding moved.
    pub bounding: BoundingReport,
}

/// Mesh, locator and smoothing matrix of one run.
#[derive(Debug, Clone)]
pub struct MeshCoupling {
    mesh: FoamMesh,
    locator: CellLocator,
    smoothing: Option<SmoothingOperator>,
    settings: CouplingSettings,
}

impl MeshCoupling {
    /// Builds the locator and (if smoothing is on) the smoothing matrix for `mesh`.
    pub fn new(mesh: FoamMesh, settings: CouplingSettings) -> CouplingResult<Self> {
        let locator = CellLocator::new(&mesh);
        let smoothing = match settings.smoothing {
            Smoothing::None => None,
            Smoothing::Diffusion { length } => Some(SmoothingOperator::new(
                &mesh,
                length,
                settings.face_weights,
            )?),
        };
        Ok(Self {
            mesh,
            locator,
            smoothing,
            settings,
        })
    }

    /// The mesh copy.
    pub fn mesh(&self) -> &FoamMesh {
        &self.mesh
    }
    /// The point locator.
    pub fn locator(&self) -> &CellLocator {
        &self.locator
    }
    /// The smoothing matrix, `None` with smoothing `none`.
    pub fn smoothing(&self) -> Option<&SmoothingOperator> {
        self.smoothing.as_ref()
    }
    /// The settings in use.
    pub fn settings(&self) -> &CouplingSettings {
        &self.settings
    }

    /// Maps particles (centres m, radii m, last cells as hints or an empty slice) to the bounded,
    /// smoothed void fraction.
    pub fn map_particles(
        &self,
        positions: &[Vector3<f64>],
        radii: &[f64],
        hints: &[Option<usize>],
    ) -> CouplingResult<MappedParticles> {
        let mapping = self.settings.void_fraction_model.map(
            &self.mesh,
            &self.locator,
            positions,
            radii,
            hints,
        )?;
        let mut solid = match &self.smoothing {
            Some(operator) => operator.smooth_solid_volume(&mapping.solid_volume)?.0,
            None => mapping.solid_volume.clone(),
        };
        let bounding = bound_solid_volume(&self.mesh, &mut solid, self.settings.void_fraction_min)?;
        let void_fraction = void_fraction_from_solid(&self.mesh, &solid);
        Ok(MappedParticles {
            mapping,
            void_fraction,
            bounding,
        })
    }

    /// The fluid velocity each particle sees (m/s) from the cell velocities `U`, consistent with
    /// the exchange fields (see `balanced_fluid_velocity`).
    pub fn fluid_velocity_at_particles(
        &self,
        mapped: &MappedParticles,
        fluid_velocity: &[Vector3<f64>],
    ) -> CouplingResult<Vec<Vector3<f64>>> {
        match self.seen_cell_velocity(fluid_velocity)? {
            Some(smoothed) => self.fluid_velocity_at_particles_from(mapped, &smoothed),
            None => self.fluid_velocity_at_particles_from(mapped, fluid_velocity),
        }
    }

    /// U smoothed by the operator of Ksl and KslUs (m/s), the cell velocities of the balanced
    /// particle velocity; `None` without smoothing (U itself is used). U is frozen over a fluid
    /// step, so a caller that needs the particle velocity twice in one step smooths it once.
    pub fn seen_cell_velocity(
        &self,
        fluid_velocity: &[Vector3<f64>],
    ) -> CouplingResult<Option<Vec<Vector3<f64>>>> {
        match &self.smoothing {
            Some(operator) => Ok(Some(
                operator
                    .smooth_vectors(fluid_velocity, "U seen by particles")?
                    .0,
            )),
            None => Ok(None),
        }
    }

    /// [`Self::fluid_velocity_at_particles`] from the cell velocities of
    /// [`Self::seen_cell_velocity`] (or U itself without smoothing).
    pub fn fluid_velocity_at_particles_from(
        &self,
        mapped: &MappedParticles,
        seen_cells: &[Vector3<f64>],
    ) -> CouplingResult<Vec<Vector3<f64>>> {
        balanced_fluid_velocity(&mapped.mapping.weights, seen_cells, None)
    }

    /// The lagged correction d_i = (I U)_i - (W U)_i that brings the velocity each particle sees
    /// from the balanced one (`balanced`, from [`Self::fluid_velocity_at_particles`]) to the
    /// `interpolation` scheme's (m/s). Empty for `MappingWeights`: there is nothing to correct,
    /// and an empty correction adds no explicit drag in [`Self::exchange_fields`].
    /// `point_velocity`: U at the mesh points, needed by `CellPoint` only (else may be empty).
    pub fn seen_velocity_correction(
        &self,
        mapped: &MappedParticles,
        positions: &[Vector3<f64>],
        fluid_velocity: &[Vector3<f64>],
        point_velocity: &[Vector3<f64>],
        balanced: &[Vector3<f64>],
    ) -> CouplingResult<Vec<Vector3<f64>>> {
        let scheme = self.settings.interpolation;
        if scheme == InterpolationScheme::MappingWeights {
            return Ok(Vec::new());
        }
        let m = &mapped.mapping;
        let seen = if scheme == InterpolationScheme::CellPoint {
            if point_velocity.len() != self.mesh.points().len() {
                return Err(CouplingError::LengthMismatch {
                    what: "U at the mesh points (interpolation cellPoint)".to_string(),
                    got: point_velocity.len(),
                    expected: self.mesh.points().len(),
                });
            }
            let bases = self.locator.tet_base_points();
            cell_point_interpolate(
                &self.mesh,
                bases,
                &m.centre_cells,
                positions,
                fluid_velocity,
                point_velocity,
                Vector3::zeros(),
            )?
        } else {
            interpolate(
                scheme,
                &self.mesh,
                &m.weights,
                &m.centre_cells,
                positions,
                fluid_velocity,
                Vector3::zeros(),
            )?
        };
        Ok(seen.iter().zip(balanced).map(|(s, b)| s - b).collect())
    }

    /// Ksl, KslUs and the explicit drag of the velocity `correction` (an empty slice: none),
    /// smoothed if on, from per-particle beta (kg/s) and velocities (m/s).
    pub fn exchange_fields(
        &self,
        mapped: &MappedParticles,
        beta: &[f64],
        particle_velocities: &[Vector3<f64>],
        correction: &[Vector3<f64>],
    ) -> CouplingResult<ExchangeFields> {
        let mut fields = assemble_exchange(
            &self.mesh,
            &mapped.mapping.weights,
            beta,
            particle_velocities,
        )?;
        if !correction.is_empty() {
            add_explicit_drag(
                &mut fields,
                &self.mesh,
                &mapped.mapping.weights,
                beta,
                correction,
            )?;
        }
        match &self.smoothing {
            Some(operator) => smooth_exchange(operator, &fields),
            None => Ok(fields),
        }
    }

    /// Both sides of the drag momentum balance for the solver's per-step assertion.
    pub fn momentum_balance(
        &self,
        fields: &ExchangeFields,
        fluid_velocity: &[Vector3<f64>],
        particle_drag_forces: &[Vector3<f64>],
    ) -> CouplingResult<MomentumBalance> {
        momentum_balance(&self.mesh, fields, fluid_velocity, particle_drag_forces)
    }
}
