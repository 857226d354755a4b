//! Error values of rust-dem (being written).
