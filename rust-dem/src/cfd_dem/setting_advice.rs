//! Start-up advice on the settings of a coupled scene: settings that cost without changing the
//! result here, and cell sizes at which the drag is known to be wrong without smoothing. Each
//! piece of advice names the demProperties entry and what to set instead; none stops the run.
//!
//! Scales: a cell's size is the cube root of its volume (for a one-cell-thick 2D mesh this
//! mixes in the thickness); the particle sizes are the smallest and largest diameters.

use crate::coupling::void_fraction::VoidFractionModel;
use crate::coupling::Smoothing;
use crate::simulation::DemSettings;

use super::CfdDemSettings;

/// Cells at least this many of the largest diameters wide map the same field with `centre` as
/// with `divided` to within the share of particles cut by a face (about 3 d / dx, each with a
/// part of its volume across): 29 point locations per particle buy little.
const DIVIDED_USEFUL_BELOW: f64 = 10.0;
/// Cells narrower than this many diameters without smoothing: the particle sees its own volume
/// in the void fraction of its cell, and its drag is too high.
const SELF_VOLUME_BELOW: f64 = 2.0;
/// A smoothing length below this share of the smallest cell spreads a field over less than
/// half a cell.
const SMOOTHING_USEFUL_ABOVE: f64 = 0.5;

/// The length scales the advice compares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneScales {
    /// The smallest cell size, m.
    pub smallest_cell: f64,
    /// The smallest particle diameter, m.
    pub smallest_diameter: f64,
    /// The largest particle diameter, m.
    pub largest_diameter: f64,
}

impl SceneScales {
    /// From the cell volumes (m3) and the particle radii (m); `None` without cells or particles.
    pub fn of(cell_volumes: &[f64], radii: &[f64]) -> Option<Self> {
        let smallest_volume = cell_volumes.iter().copied().fold(f64::INFINITY, f64::min);
        let smallest_radius = radii.iter().copied().fold(f64::INFINITY, f64::min);
        let largest_radius = radii.iter().copied().fold(0.0, f64::max);
        (smallest_volume.is_finite() && smallest_radius.is_finite()).then(|| Self {
            smallest_cell: smallest_volume.cbrt(),
            smallest_diameter: 2.0 * smallest_radius,
            largest_diameter: 2.0 * largest_radius,
        })
    }
}

/// The advice for `settings` and `dem` on a scene of `scales`, one message per finding.
pub fn setting_advice(
    settings: &CfdDemSettings,
    dem: &DemSettings,
    scales: &SceneScales,
) -> Vec<String> {
    let mut advice = Vec::new();
    let cells_per_diameter = scales.smallest_cell / scales.largest_diameter;
    match settings.mapping.smoothing {
        Smoothing::Diffusion { length }
            if length < SMOOTHING_USEFUL_ABOVE * scales.smallest_cell =>
        {
            advice.push(format!(
                "smoothing.length {length:.3e} m is below half the smallest cell ({:.3e} m): the \
                 smoothing spreads the fields over less than half a cell and costs a solve per \
                 field every fluid step; set smoothing {{ type none; }}, or a length of 2-3 \
                 particle diameters ({:.3e} m) where cells are smaller than 2 diameters",
                scales.smallest_cell,
                3.0 * scales.largest_diameter
            ));
        }
        Smoothing::None
            if scales.smallest_cell < SELF_VOLUME_BELOW * scales.largest_diameter
                && settings.drag_averaging_radius == 0.0 =>
        {
            advice.push(format!(
                "the smallest cell ({:.3e} m) is {cells_per_diameter:.2} particle diameters \
                 ({:.3e} m), smoothing is none and dragAveragingRadius 0: a particle then sees \
                 its own volume in the void fraction of its cell and its drag is too high (a \
                 lone sphere settles too slowly); set dragAveragingRadius 3 (the drag sees the \
                 void fraction over 3 diameters around the particle), or smoothing {{ type \
                 diffusion; length {:.3e}; }} (3 diameters)",
                scales.smallest_cell,
                scales.largest_diameter,
                3.0 * scales.largest_diameter
            ));
        }
        _ => {}
    }
    if settings.mapping.void_fraction_model == VoidFractionModel::Divided
        && cells_per_diameter >= DIVIDED_USEFUL_BELOW
    {
        advice.push(format!(
            "voidFractionModel divided with cells at least {cells_per_diameter:.1} particle \
             diameters wide: centre gives nearly the same void fraction (only particles cut by \
             a face differ) and locates 1 point per particle instead of 29; set \
             voidFractionModel centre"
        ));
    }
    if dem.rolling_model != "none" && dem.materials.iter().all(|m| m.rolling_friction == 0.0) {
        advice.push(format!(
            "rollingModel {} with rollingFriction 0 in every material: no rolling torque acts; \
             set rollingModel none, or a rollingFriction in the materials",
            dem.rolling_model
        ));
    }
    advice
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Material;

    fn glass(rolling_friction: f64) -> Material {
        Material {
            density: 2500.0,
            youngs_modulus: 5e6,
            poisson_ratio: 0.45,
            restitution: 0.3,
            friction: 0.5,
            rolling_friction,
        }
    }

    fn scales(cell: f64, diameter: f64) -> SceneScales {
        SceneScales::of(&[cell.powi(3), 8.0 * cell.powi(3)], &[0.5 * diameter]).unwrap()
    }

    fn with(smoothing: Smoothing, model: VoidFractionModel) -> CfdDemSettings {
        let mut settings = CfdDemSettings::default();
        settings.mapping.smoothing = smoothing;
        settings.mapping.void_fraction_model = model;
        settings
    }

    fn dem(rolling_model: &str, rolling_friction: f64) -> DemSettings {
        DemSettings {
            rolling_model: rolling_model.into(),
            materials: vec![glass(rolling_friction)],
            ..DemSettings::default()
        }
    }

    #[test]
    fn scales_are_the_smallest_cell_and_the_diameter_range() {
        let found = SceneScales::of(&[8e-9, 1e-9, 27e-9], &[1e-3, 2e-3]).unwrap();
        assert!((found.smallest_cell - 1e-3).abs() < 1e-15);
        assert_eq!(
            (found.smallest_diameter, found.largest_diameter),
            (2e-3, 4e-3)
        );
        assert!(SceneScales::of(&[1e-9], &[]).is_none());
    }

    #[test]
    fn each_finding_names_its_entry_and_only_where_it_applies() {
        let none = Smoothing::None;
        let divided = VoidFractionModel::Divided;
        let centre = VoidFractionModel::Centre;
        // A fine mesh (cells of one diameter) without smoothing: the self-volume warning.
        let fine = setting_advice(
            &with(none, divided),
            &dem("none", 0.0),
            &scales(2.7e-3, 2.7e-3),
        );
        assert_eq!(fine.len(), 1, "{fine:?}");
        assert!(fine[0].contains("smoothing is none") && fine[0].contains("8.100e-3"));
        // The same mesh with the drag's void fraction averaged over 3 diameters: nothing to say.
        let mut averaged = with(none, divided);
        averaged.drag_averaging_radius = 3.0;
        assert!(setting_advice(&averaged, &dem("none", 0.0), &scales(2.7e-3, 2.7e-3)).is_empty());
        // The same mesh smoothed over 3 diameters: nothing to say.
        let smoothed = Smoothing::Diffusion { length: 8.1e-3 };
        assert!(setting_advice(
            &with(smoothed, divided),
            &dem("none", 0.0),
            &scales(2.7e-3, 2.7e-3)
        )
        .is_empty());
        // Cells of 3 diameters, centre, no smoothing: nothing to say.
        assert!(setting_advice(
            &with(none, centre),
            &dem("none", 0.0),
            &scales(8.1e-3, 2.7e-3)
        )
        .is_empty());
        // A smoothing length of a fifth of the cell.
        let short = Smoothing::Diffusion { length: 2e-3 };
        let text = setting_advice(&with(short, centre), &dem("none", 0.0), &scales(1e-2, 1e-3));
        assert!(
            text.len() == 1 && text[0].starts_with("smoothing.length"),
            "{text:?}"
        );
        // Cells of 12 diameters mapped with divided.
        let coarse = setting_advice(
            &with(none, divided),
            &dem("none", 0.0),
            &scales(1.2e-2, 1e-3),
        );
        assert!(
            coarse.len() == 1 && coarse[0].contains("voidFractionModel centre"),
            "{coarse:?}"
        );
        // Rolling resistance with no rolling friction anywhere, and with some.
        let rolling = setting_advice(&with(none, centre), &dem("epsd", 0.0), &scales(8e-3, 2e-3));
        assert!(
            rolling.len() == 1 && rolling[0].contains("rollingModel epsd"),
            "{rolling:?}"
        );
        assert!(
            setting_advice(&with(none, centre), &dem("epsd", 0.1), &scales(8e-3, 2e-3)).is_empty()
        );
    }
}
