//! The settings of the coupling step (the coupling part of demProperties), checked in one place.

use crate::coupling::drag::DragModel;
use crate::coupling::void_fraction::VoidFractionModel;
use crate::coupling::{CouplingSettings, FaceWeightScheme, InterpolationScheme, Smoothing};

use super::coupling_mode::CouplingMode;
use super::fluid_force::FluidForce;

/// Usage (demProperties entry, default):
///
/// | field                  | entry                 | default          |
/// |------------------------|-----------------------|------------------|
/// | mode                   | `coupling`            | `off`            |
/// | mapping.void_fraction_model | `voidFractionModel` | `divided`     |
/// | mapping.void_fraction_min   | `voidFractionMin`   | 0.3           |
/// | mapping.smoothing      | `smoothing { type; length; }` | `none`   |
/// | mapping.interpolation  | `interpolation`       | `mappingWeights` |
/// | dem_time_step_fraction | `demTimeStepFraction` | 0.2              |
/// | drag                   | `dragModel`           | `DiFelice`       |
/// | forces                 | `forces`              | both             |
/// | coarse_graining        | `coarseGraining`      | 1                |
/// | drag_averaging_radius  | `dragAveragingRadius` | 0                |
#[derive(Debug, Clone, PartialEq)]
pub struct CfdDemSettings {
    /// `coupling`.
    pub mode: CouplingMode,
    /// Mapping, smoothing, bounding and interpolation.
    pub mapping: CouplingSettings,
    /// chi of eq. 17: dt_DEM <= chi dt_Rayleigh, in (0, 0.5].
    pub dem_time_step_fraction: f64,
    /// `dragModel`.
    pub drag: DragModel,
    /// `forces`: the fluid forces besides drag.
    pub forces: Vec<FluidForce>,
    /// `coarseGraining` k (>= 1): each sphere is a parcel of k real particles' diameter standing
    /// for k^3 of them; its drag is k^3 times that of a real particle of diameter d / k
    /// (Bierwisch et al. 2009; Radl et al. 2011). 1 simulates every particle.
    pub coarse_graining: f64,
    /// `dragAveragingRadius`, in particle diameters: the drag sees the void fraction averaged
    /// over a sphere of this radius around the particle ([`SphereAverage`]); 0 takes it from
    /// the cells the particle maps into, which on cells smaller than about 2 diameters holds
    /// mostly the particle's own volume.
    ///
    /// [`SphereAverage`]: crate::coupling::void_fraction::SphereAverage
    pub drag_averaging_radius: f64,
}

/// The range of `dragAveragingRadius` other than 0, in particle diameters: below half a diameter
/// the sphere lies inside the particle; beyond 20 each average visits some 10^5 cells per
/// particle on cells of half a diameter.
pub const DRAG_AVERAGING_RADIUS_RANGE: (f64, f64) = (0.5, 20.0);

impl Default for CfdDemSettings {
    /// The defaults demIsoFoam prints and uses when an entry is left out.
    fn default() -> Self {
        Self {
            mode: CouplingMode::Off,
            mapping: CouplingSettings {
                void_fraction_model: VoidFractionModel::Divided,
                smoothing: Smoothing::None,
                void_fraction_min: 0.3,
                face_weights: FaceWeightScheme::Orthogonal,
                interpolation: InterpolationScheme::MappingWeights,
            },
            dem_time_step_fraction: 0.2,
            drag: DragModel::DiFelice,
            forces: FluidForce::ALL.to_vec(),
            coarse_graining: 1.0,
            drag_averaging_radius: 0.0,
        }
    }
}

fn check_range(entry: &str, value: f64, valid: &str, ok: bool) -> Result<(), String> {
    // `ok` is false for NaN too, so a NaN setting is reported, never used.
    if ok {
        Ok(())
    } else {
        Err(format!("entry '{entry}' is {value}; valid range: {valid}"))
    }
}

impl CfdDemSettings {
    /// Checks every number; the message names the demProperties entry and the valid range.
    pub fn validate(&self) -> Result<(), String> {
        check_range(
            "coarseGraining",
            self.coarse_graining,
            ">= 1 (1: no coarse graining)",
            self.coarse_graining >= 1.0 && self.coarse_graining.is_finite(),
        )?;
        let (low, high) = DRAG_AVERAGING_RADIUS_RANGE;
        let radius = self.drag_averaging_radius;
        check_range(
            "dragAveragingRadius",
            radius,
            &format!("0 (the particle's own cells) or {low} to {high} particle diameters"),
            radius == 0.0 || (low..=high).contains(&radius),
        )?;
        let eps_min = self.mapping.void_fraction_min;
        check_range(
            "voidFractionMin",
            eps_min,
            "0 < value < 1",
            eps_min > 0.0 && eps_min < 1.0,
        )?;
        if let Smoothing::Diffusion { length } = self.mapping.smoothing {
            check_range(
                "smoothing.length",
                length,
                "> 0 m for smoothing type diffusion",
                length > 0.0 && length.is_finite(),
            )?;
        }
        let chi = self.dem_time_step_fraction;
        check_range(
            "demTimeStepFraction",
            chi,
            "0 < value <= 0.5",
            chi > 0.0 && chi <= 0.5,
        )
    }

    /// True when `force` is on.
    pub fn has_force(&self, force: FluidForce) -> bool {
        self.forces.contains(&force)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_numbers_name_the_entry() {
        let cases: [(fn(&mut CfdDemSettings), &str); 6] = [
            (|s| s.drag_averaging_radius = 0.2, "dragAveragingRadius"),
            (
                |s| s.drag_averaging_radius = f64::NAN,
                "dragAveragingRadius",
            ),
            (|s| s.mapping.void_fraction_min = 1.0, "voidFractionMin"),
            (
                |s| s.dem_time_step_fraction = f64::NAN,
                "demTimeStepFraction",
            ),
            (|s| s.dem_time_step_fraction = 0.6, "demTimeStepFraction"),
            (
                |s| s.mapping.smoothing = Smoothing::Diffusion { length: 0.0 },
                "smoothing.length",
            ),
        ];
        assert_eq!(CfdDemSettings::default().validate(), Ok(()));
        for (spoil, entry) in cases {
            let mut settings = CfdDemSettings::default();
            spoil(&mut settings);
            let error = settings.validate().expect_err(entry);
            assert!(error.starts_with(&format!("entry '{entry}'")), "{error}");
        }
    }
}
