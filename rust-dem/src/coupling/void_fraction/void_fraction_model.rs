//! Selection of the void-fraction model by name (`voidFractionModel` in demProperties).

use nalgebra::Vector3;

use super::super::coupling_error::{CouplingError, CouplingResult};
use super::super::locate::CellLocator;
use super::super::mesh::FoamMesh;
use super::centre::map_centre;
use super::divided::map_divided;
use super::mapping_result::MappingResult;

/// The void-fraction (mapping) models.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VoidFractionModel {
    /// `centre`: whole particle to the cell of its centre.
    Centre,
    /// `divided`: 29 points of equal volume (default).
    Divided,
}

impl VoidFractionModel {
    /// Valid names, as written in demProperties.
    pub const NAMES: [&'static str; 2] = ["centre", "divided"];

    /// The model for a name; an unknown name is an error listing the valid ones.
    pub fn from_name(name: &str) -> CouplingResult<Self> {
        match name {
            "centre" => Ok(Self::Centre),
            "divided" => Ok(Self::Divided),
            _ => Err(CouplingError::UnknownModel {
                entry: "voidFractionModel".to_string(),
                name: name.to_string(),
                valid: Self::NAMES.join(", "),
            }),
        }
    }

    /// The name as written in demProperties.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Centre => "centre",
            Self::Divided => "divided",
        }
    }

    /// Maps the particles with this model (see [`map_centre`], [`map_divided`]).
    pub fn map(
        &self,
        mesh: &FoamMesh,
        locator: &CellLocator,
        positions: &[Vector3<f64>],
        radii: &[f64],
        hints: &[Option<usize>],
    ) -> CouplingResult<MappingResult> {
        match self {
            Self::Centre => map_centre(mesh, locator, positions, radii, hints),
            Self::Divided => map_divided(mesh, locator, positions, radii, hints),
        }
    }
}
