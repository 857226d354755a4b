//! What a wall reports for one particle: the contacts it has with the wall's features.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Which feature of a wall the contact point lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum WallFeature {
    /// Interior of a face (a plane, or a triangle's face region).
    Face,
    /// An edge of a triangle.
    Edge,
    /// A vertex of a triangle.
    Vertex,
}

/// One contact between a sphere and a wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallContact {
    /// Unit normal from the wall towards the particle centre.
    pub normal: Vector3<f64>,
    /// Overlap = radius - distance from the centre to the contact point, m (> 0).
    pub overlap: f64,
    /// Closest point of the wall to the particle centre, m.
    pub point: Vector3<f64>,
    /// Velocity of the wall (prescribed translation), m/s.
    pub wall_velocity: Vector3<f64>,
    /// Stable key for the contact history: [`feature_key`] of the wall index and the sub-feature
    /// (plane: 0; mesh: the flat group of coplanar triangles the contact belongs to, so that a
    /// particle rolling across the triangles of one flat face keeps its history).
    pub feature: u64,
    /// Face, edge or vertex contact.
    pub kind: WallFeature,
    /// Material index of the wall (into the material table).
    pub material: u16,
}

/// History key of sub-feature `sub` of wall `wall_index`: `wall_index << 32 | sub`.
#[inline]
pub fn feature_key(wall_index: u32, sub: u32) -> u64 {
    ((wall_index as u64) << 32) | sub as u64
}
