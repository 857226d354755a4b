//! The cxx bridge between demIsoFoam and rust-dem (filled by the build-chain work).
