//! Drag correlations, one file per correlation; all return beta (kg/s) with
//! F_drag = beta (u_f - v_p) (see [`DragInput`] for the convention).

mod beetstra_2007;
mod di_felice_1994;
mod drag_input;
mod drag_model;
mod gidaspow_1994;
mod schiller_naumann_1935;

pub use beetstra_2007::{beetstra_beta, beetstra_dimensionless_drag};
pub use di_felice_1994::{dallavalle_drag_coefficient, di_felice_beta, di_felice_exponent};
pub use drag_input::DragInput;
pub use drag_model::DragModel;
pub use gidaspow_1994::{gidaspow_beta, GIDASPOW_SWITCH};
pub use schiller_naumann_1935::{schiller_naumann_beta, schiller_naumann_drag_coefficient};
