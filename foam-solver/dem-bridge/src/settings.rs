//! Conversion of the shared settings enums and structs into rust-dem's types, and the lists of
//! valid names the C++ side reads and prints (each list is rust-dem's, or for the fill types
//! this file's).

use rust_dem::cfd_dem::{CfdDemSettings, CouplingMode, FluidForce};
use rust_dem::contact::{NormalModel, RollingModel, TangentialModel};
use rust_dem::coupling::drag::DragModel;
use rust_dem::coupling::void_fraction::VoidFractionModel;
use rust_dem::coupling::{InterpolationScheme, Smoothing};
use rust_dem::simulation::DemSettings;

use crate::ffi;

/// Valid `particles.<fill>.type` names, in the order of [`ffi::FillMethod`].
pub const FILL_METHODS: [&str; 3] = ["lattice", "random", "file"];
/// Valid `distribution.type` names.
pub const DISTRIBUTION_TYPES: [&str; 1] = ["uniform"];

/// The valid names of `choice`, in the order of its enum's variants.
pub fn choice_names(choice: ffi::Choice) -> Vec<String> {
    let names: &[&str] = match choice {
        ffi::Choice::CouplingMode => &CouplingMode::NAMES,
        ffi::Choice::VoidFractionModel => &VoidFractionModel::NAMES,
        ffi::Choice::SmoothingType => &Smoothing::NAMES,
        ffi::Choice::Interpolation => &InterpolationScheme::NAMES,
        ffi::Choice::DragModel => &DragModel::NAMES,
        ffi::Choice::FluidForce => &FluidForce::NAMES,
        ffi::Choice::NormalModel => &NormalModel::NAMES,
        ffi::Choice::TangentialModel => &TangentialModel::NAMES,
        ffi::Choice::RollingModel => &RollingModel::NAMES,
        ffi::Choice::FillMethod => &FILL_METHODS,
        ffi::Choice::DistributionType => &DISTRIBUTION_TYPES,
        _ => &[],
    };
    names.iter().map(|name| name.to_string()).collect()
}

pub(crate) fn coupling_mode(mode: ffi::CouplingMode) -> CouplingMode {
    match mode {
        ffi::CouplingMode::OneWay => CouplingMode::OneWay,
        ffi::CouplingMode::TwoWay => CouplingMode::TwoWay,
        _ => CouplingMode::Off,
    }
}

fn void_fraction_model(model: ffi::VoidFractionModel) -> VoidFractionModel {
    match model {
        ffi::VoidFractionModel::Centre => VoidFractionModel::Centre,
        _ => VoidFractionModel::Divided,
    }
}

fn interpolation(scheme: ffi::Interpolation) -> InterpolationScheme {
    match scheme {
        ffi::Interpolation::Cell => InterpolationScheme::Cell,
        ffi::Interpolation::InverseDistance => InterpolationScheme::InverseDistance,
        ffi::Interpolation::CellPoint => InterpolationScheme::CellPoint,
        _ => InterpolationScheme::MappingWeights,
    }
}

pub(crate) fn drag_model(model: ffi::DragModel) -> DragModel {
    match model {
        ffi::DragModel::Gidaspow => DragModel::Gidaspow,
        ffi::DragModel::Beetstra => DragModel::Beetstra,
        ffi::DragModel::SchillerNaumann => DragModel::SchillerNaumann,
        _ => DragModel::DiFelice,
    }
}

pub(crate) fn fluid_force(force: ffi::FluidForce) -> FluidForce {
    match force {
        ffi::FluidForce::ViscousStress => FluidForce::ViscousStress,
        _ => FluidForce::PressureGradient,
    }
}

/// The name at position `repr` of `names`: the contact models cross as shared enums whose
/// values are the positions of their names, and rust-dem's `DemSettings` takes the names.
fn name_at(names: &[&'static str], repr: u8) -> &'static str {
    // C++ builds the value from a position in the list, so it is in range; the first name (the
    // default) otherwise.
    names.get(repr as usize).copied().unwrap_or(names[0])
}

pub(crate) fn normal_model_name(model: ffi::NormalModel) -> &'static str {
    name_at(&NormalModel::NAMES, model.repr)
}

pub(crate) fn tangential_model_name(model: ffi::TangentialModel) -> &'static str {
    name_at(&TangentialModel::NAMES, model.repr)
}

pub(crate) fn rolling_model_name(model: ffi::RollingModel) -> &'static str {
    name_at(&RollingModel::NAMES, model.repr)
}

/// rust-dem's settings of the coupling step from the bridge's, with the drag model and fluid
/// forces of the particle setup.
pub(crate) fn cfd_dem_settings(
    settings: &ffi::CouplingSettings,
    drag: ffi::DragModel,
    forces: &[ffi::FluidForce],
) -> CfdDemSettings {
    let defaults = CfdDemSettings::default();
    let smoothing = match settings.smoothing_type {
        ffi::SmoothingType::Diffusion => Smoothing::Diffusion {
            length: settings.smoothing_length,
        },
        _ => Smoothing::None,
    };
    CfdDemSettings {
        mode: coupling_mode(settings.coupling_mode),
        mapping: rust_dem::coupling::CouplingSettings {
            void_fraction_model: void_fraction_model(settings.void_fraction_model),
            smoothing,
            void_fraction_min: settings.void_fraction_min,
            interpolation: interpolation(settings.interpolation),
            ..defaults.mapping
        },
        dem_time_step_fraction: settings.dem_time_step_fraction,
        drag: drag_model(drag),
        forces: forces.iter().map(|f| fluid_force(*f)).collect(),
        coarse_graining: settings.coarse_graining,
        drag_averaging_radius: settings.drag_averaging_radius,
    }
}

/// The defaults of the overlap checks (rust-dem's [`DemSettings::default`]).
pub fn default_overlap_limits() -> ffi::OverlapLimits {
    let defaults = DemSettings::default();
    ffi::OverlapLimits {
        initial_tolerance: defaults.initial_overlap_tolerance,
        limit: defaults.blow_up_overlap,
    }
}

/// The defaults of the coupling settings (rust-dem's [`CfdDemSettings::default`]).
pub fn default_settings() -> ffi::CouplingSettings {
    let defaults = CfdDemSettings::default();
    let mapping = defaults.mapping;
    let (smoothing_type, smoothing_length) = match mapping.smoothing {
        Smoothing::Diffusion { length } => (ffi::SmoothingType::Diffusion, length),
        Smoothing::None => (ffi::SmoothingType::None, 0.0),
    };
    ffi::CouplingSettings {
        coupling_mode: match defaults.mode {
            CouplingMode::Off => ffi::CouplingMode::Off,
            CouplingMode::OneWay => ffi::CouplingMode::OneWay,
            CouplingMode::TwoWay => ffi::CouplingMode::TwoWay,
        },
        void_fraction_model: match mapping.void_fraction_model {
            VoidFractionModel::Centre => ffi::VoidFractionModel::Centre,
            VoidFractionModel::Divided => ffi::VoidFractionModel::Divided,
        },
        void_fraction_min: mapping.void_fraction_min,
        smoothing_type,
        smoothing_length,
        dem_time_step_fraction: defaults.dem_time_step_fraction,
        coarse_graining: defaults.coarse_graining,
        drag_averaging_radius: defaults.drag_averaging_radius,
        interpolation: match mapping.interpolation {
            InterpolationScheme::MappingWeights => ffi::Interpolation::MappingWeights,
            InterpolationScheme::Cell => ffi::Interpolation::Cell,
            InterpolationScheme::InverseDistance => ffi::Interpolation::InverseDistance,
            InterpolationScheme::CellPoint => ffi::Interpolation::CellPoint,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The C++ side turns the position of a name in `choice_names` into the enum value
    // (static_cast), so position k must convert to the rust-dem value named NAMES[k].
    #[test]
    fn names_are_in_the_order_of_the_shared_enums() {
        let names = |c| choice_names(c);
        let modes = [
            ffi::CouplingMode::Off,
            ffi::CouplingMode::OneWay,
            ffi::CouplingMode::TwoWay,
        ];
        for (k, m) in modes.iter().enumerate() {
            assert_eq!(m.repr as usize, k);
            assert_eq!(
                coupling_mode(*m).name(),
                names(ffi::Choice::CouplingMode)[k]
            );
        }
        let models = [
            ffi::VoidFractionModel::Centre,
            ffi::VoidFractionModel::Divided,
        ];
        for (k, m) in models.iter().enumerate() {
            assert_eq!(m.repr as usize, k);
            assert_eq!(
                void_fraction_model(*m).name(),
                names(ffi::Choice::VoidFractionModel)[k]
            );
        }
        let schemes = [
            ffi::Interpolation::MappingWeights,
            ffi::Interpolation::Cell,
            ffi::Interpolation::InverseDistance,
            ffi::Interpolation::CellPoint,
        ];
        for (k, s) in schemes.iter().enumerate() {
            assert_eq!(s.repr as usize, k);
            assert_eq!(
                interpolation(*s).name(),
                names(ffi::Choice::Interpolation)[k]
            );
        }
        let drags = [
            ffi::DragModel::DiFelice,
            ffi::DragModel::Gidaspow,
            ffi::DragModel::Beetstra,
            ffi::DragModel::SchillerNaumann,
        ];
        for (k, d) in drags.iter().enumerate() {
            assert_eq!(d.repr as usize, k);
            assert_eq!(drag_model(*d).name(), names(ffi::Choice::DragModel)[k]);
        }
        let forces = [
            ffi::FluidForce::PressureGradient,
            ffi::FluidForce::ViscousStress,
        ];
        for (k, f) in forces.iter().enumerate() {
            assert_eq!(f.repr as usize, k);
            assert_eq!(fluid_force(*f).name(), names(ffi::Choice::FluidForce)[k]);
        }
        assert_eq!(ffi::SmoothingType::Diffusion.repr, 1);
        assert_eq!(names(ffi::Choice::SmoothingType), ["none", "diffusion"]);
        assert_eq!(
            normal_model_name(ffi::NormalModel::Hertz),
            names(ffi::Choice::NormalModel)[0]
        );
        let tangential = [ffi::TangentialModel::Mindlin, ffi::TangentialModel::None];
        for (k, t) in tangential.iter().enumerate() {
            assert_eq!(t.repr as usize, k);
            assert_eq!(
                tangential_model_name(*t),
                names(ffi::Choice::TangentialModel)[k]
            );
        }
        let rolling = [
            ffi::RollingModel::None,
            ffi::RollingModel::ConstantTorque,
            ffi::RollingModel::Epsd,
        ];
        for (k, r) in rolling.iter().enumerate() {
            assert_eq!(r.repr as usize, k);
            assert_eq!(rolling_model_name(*r), names(ffi::Choice::RollingModel)[k]);
        }
        assert_eq!(ffi::FillMethod::File.repr, 2);
        assert_eq!(names(ffi::Choice::FillMethod)[2], "file");
    }

    #[test]
    fn defaults_are_rust_dems() {
        // The default voidFractionModel is divided (ARCHITECTURE.md section 5 recommends it).
        let defaults = default_settings();
        assert_eq!(
            defaults.void_fraction_model,
            ffi::VoidFractionModel::Divided
        );
        assert_eq!(defaults.coupling_mode, ffi::CouplingMode::Off);
        assert_eq!(defaults.void_fraction_min, 0.3);
        assert_eq!(defaults.dem_time_step_fraction, 0.2);
    }
}
