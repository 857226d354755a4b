//! Particle output for ParaView: one VTK XML PolyData file (`.vtp`, inline base64 binary) per write
//! time with id, diameter, velocity, angular velocity and force, and a ParaView `.series` index.

mod series;
mod vtp;

pub use series::{SeriesEntry, VtpSeries};
pub use vtp::{vtp_bytes, write_vtp, ParticleFrame};
