//! walls (being written).
