//! particles (being written).
