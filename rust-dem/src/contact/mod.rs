//! contact (being written).
