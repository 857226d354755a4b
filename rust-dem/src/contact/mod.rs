//! Contact laws: materials and pair tables, Hertz normal force with restitution damping,
//! Mindlin tangential force with history and Coulomb limit, optional rolling resistance
//! (constant torque or EPSD), composed by name in [`ContactModel`].
//!
//! The damping factor is derived from the coefficient of restitution so that the clamped Hertz
//! contact realises it (restitution_calibration.rs; the LIGGGHTS/Tsuji formula is available as
//! [`RestitutionDamping::Tsuji`] through [`PairTable::with_damping`]).
//!
//! Not included: cohesion, adhesion (JKR), plasticity, twisting resistance.

pub mod contact_model;
pub mod hertz_impact;
pub mod material;
pub mod normal_hertz;
pub mod restitution_calibration;
pub mod rolling_constant_torque;
pub mod rolling_epsd;
pub mod tangential_mindlin;

pub use contact_model::{
    rolling_inertia_of_pair, ContactForces, ContactGeometry, ContactHistory, ContactLaw,
    ContactModel, NormalModel, RollingModel, TangentialModel,
};
pub use hertz_impact::HertzImpact;
pub use material::{damping_factor_from_restitution, Material, PairProps, PairTable};
pub use restitution_calibration::{
    calibrated_damping_factor, hertz_restitution, RestitutionDamping,
};
