//! neighbour (being written).
