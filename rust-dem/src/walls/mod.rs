//! Walls: infinite planes and triangle meshes, each with a prescribed translational velocity,
//! and the sphere-wall contact geometry (face, edge and vertex contacts, filtered so that a flat
//! surface is touched once). The contact law itself is [`crate::contact::ContactModel`], with
//! the wall as a partner of infinite mass and radius.
//!
//! Not included: rotating walls, deforming meshes, inside/outside tests for meshes.

pub mod closest_point_triangle;
pub mod plane;
pub mod triangle_mesh;
pub mod wall_contact;
pub mod wall_set;

pub use closest_point_triangle::{closest_point_on_triangle, TriangleRegion};
pub use plane::Plane;
pub use triangle_mesh::TriangleMesh;
pub use wall_contact::{feature_key, WallContact, WallFeature};
pub use wall_set::Walls;
