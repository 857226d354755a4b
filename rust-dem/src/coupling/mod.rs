//! coupling (being written).
