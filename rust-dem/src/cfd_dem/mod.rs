//! The coupling step of demIsoFoam (docs/ARCHITECTURE.md section 6, steps 1-3) as one object, [`CfdDem`]:
//! it owns the DEM [`Simulation`](crate::simulation::Simulation), the mesh coupling and the lagged
//! exchange state, takes the fluid's cell fields each fluid step and returns the exchange fields
//! and a [`StepReport`]. The restart file of a coupled run holds all of it.

mod cfd_dem_error;
mod cfd_dem_settings;
mod coupled_step;
mod coupling_mode;
mod fluid_force;
mod lagged_exchange;
mod restart_file;
mod setting_advice;
mod step_report;
mod sub_steps;
mod wall_force;

pub use cfd_dem_error::{CfdDemError, CfdDemResult};
pub use cfd_dem_settings::CfdDemSettings;
pub use coupled_step::{CfdDem, ExchangeOutput, FluidFields};
pub use coupling_mode::CouplingMode;
pub use fluid_force::FluidForce;
pub use restart_file::{RestartDifference, CFD_DEM_RESTART_MAGIC, CFD_DEM_RESTART_VERSION};
pub use setting_advice::{setting_advice, SceneScales};
pub use step_report::StepReport;
pub use sub_steps::sub_step_count;
pub use wall_force::{fluid_impulse, wall_force_from_momentum};
