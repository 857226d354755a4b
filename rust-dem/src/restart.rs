//! Restart files: the complete state of a [`Simulation`] (settings, materials and pair table,
//! particles in storage order, neighbour lists with the tangential/rolling contact history and
//! the skin reference positions, wall positions and wall contact history, step, time, time step),
//! so that a run continued from a file is bit-identical to the uninterrupted run.
//! There is no random number generator state: nothing in a step is random.
//!
//! Format (little endian):
//!
//! | bytes | content                                                   |
//! |-------|-----------------------------------------------------------|
//! | 16    | magic `RUSTDEM-RESTART`, NUL-padded                       |
//! | 4     | format version (u32), currently [`RESTART_VERSION`]       |
//! | 8     | payload length in bytes (u64)                             |
//! | 4     | CRC-32 (IEEE) of the payload (u32)                        |
//! | n     | payload: the state encoded with bincode 1                 |
//!
//! A file with another magic, another version, a wrong length or a wrong checksum is rejected
//! with an error that says which.

use std::path::Path;

use crate::error::{DemError, DemResult};
use crate::simulation::Simulation;

/// Magic bytes at the start of every restart file.
pub const RESTART_MAGIC: &[u8; 16] = b"RUSTDEM-RESTART\0";
/// Version of the restart format written by this build; files of other versions are rejected.
pub const RESTART_VERSION: u32 = 1;
const HEADER_LENGTH: usize = 16 + 4 + 8 + 4;

/// `payload` behind the header of a restart file: `magic`, `version`, length and CRC-32.
pub(crate) fn frame_restart(magic: &[u8; 16], version: u32, payload: &[u8]) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(HEADER_LENGTH + payload.len());
    bytes.extend_from_slice(magic);
    bytes.extend_from_slice(&version.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    bytes.extend_from_slice(payload);
    bytes
}

/// The payload of a restart file framed by [`frame_restart`], after checking its magic
/// (`kind` names the file kind in the message), version, length and checksum.
pub(crate) fn unframe_restart<'a>(
    bytes: &'a [u8],
    magic: &[u8; 16],
    version: u32,
    kind: &str,
    name: &str,
) -> DemResult<&'a [u8]> {
    let fail = |reason: String| DemError::Restart {
        path: name.into(),
        reason,
    };
    if bytes.len() < HEADER_LENGTH || &bytes[..16] != magic {
        return Err(fail(format!(
            "not a {kind} restart file (the header magic is missing)"
        )));
    }
    let word =
        |range: std::ops::Range<usize>| -> [u8; 4] { bytes[range].try_into().unwrap_or([0; 4]) };
    let found = u32::from_le_bytes(word(16..20));
    if found != version {
        return Err(fail(format!(
            "format version {found} is not supported; this build reads version {version} \
             (rerun from the initial state or with the build that wrote it)"
        )));
    }
    let length = u64::from_le_bytes(bytes[20..28].try_into().unwrap_or([0; 8])) as usize;
    let payload = &bytes[HEADER_LENGTH..];
    if payload.len() != length {
        return Err(fail(format!(
            "truncated or padded: the header announces {length} bytes of state, the file holds {}",
            payload.len()
        )));
    }
    let stored = u32::from_le_bytes(word(28..32));
    let actual = crc32fast::hash(payload);
    if stored != actual {
        return Err(fail(format!(
            "checksum mismatch (stored {stored:08x}, computed {actual:08x}): the file is corrupt"
        )));
    }
    Ok(payload)
}

/// Writes `bytes` to `path` atomically: to `path.tmp`, then renamed.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> DemResult<()> {
    let temporary = path.with_extension("tmp");
    let io = |source| DemError::Io {
        path: path.display().to_string(),
        source,
    };
    std::fs::write(&temporary, bytes).map_err(io)?;
    std::fs::rename(&temporary, path).map_err(io)?;
    Ok(())
}

impl Simulation {
    /// The restart file content for the current state.
    pub fn to_restart_bytes(&self) -> DemResult<Vec<u8>> {
        let payload = bincode::serialize(self).map_err(|e| DemError::Restart {
            path: "<memory>".into(),
            reason: format!("cannot encode the state: {e}"),
        })?;
        Ok(frame_restart(RESTART_MAGIC, RESTART_VERSION, &payload))
    }

    /// Rebuilds a simulation from restart file content; `name` (a path or `<memory>`) is used in
    /// error messages.
    pub fn from_restart_bytes(bytes: &[u8], name: &str) -> DemResult<Self> {
        let payload = unframe_restart(bytes, RESTART_MAGIC, RESTART_VERSION, "rust-dem", name)?;
        let mut simulation: Simulation =
            bincode::deserialize(payload).map_err(|e| DemError::Restart {
                path: name.into(),
                reason: format!("cannot decode the state: {e}"),
            })?;
        simulation.after_restart_load();
        Ok(simulation)
    }

    /// Rebuilds a simulation from its serialized state inside another restart payload.
    pub(crate) fn from_restart_state(mut simulation: Simulation) -> Self {
        simulation.after_restart_load();
        simulation
    }

    /// Writes a restart file (atomically: to `path.tmp`, then renamed).
    pub fn save_restart(&self, path: &Path) -> DemResult<()> {
        write_atomically(path, &self.to_restart_bytes()?)
    }

    /// Reads a restart file written by [`Simulation::save_restart`].
    pub fn load_restart(path: &Path) -> DemResult<Self> {
        let bytes = std::fs::read(path).map_err(|source| DemError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_restart_bytes(&bytes, &path.display().to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Material;
    use crate::init::InitialParticle;
    use crate::simulation::DemSettings;
    use crate::walls::Walls;
    use nalgebra::Vector3;

    fn small() -> Simulation {
        let mut settings = DemSettings::default();
        settings.materials = vec![Material {
            density: 2500.0,
            youngs_modulus: 1e7,
            poisson_ratio: 0.3,
            restitution: 0.8,
            friction: 0.4,
            rolling_friction: 0.0,
        }];
        let particles: Vec<InitialParticle> = (0..10)
            .map(|i| InitialParticle::at_rest(Vector3::new(i as f64 * 2.0e-3, 0.0, 0.0), 1e-3))
            .collect();
        Simulation::new(settings, &particles, Walls::default()).unwrap()
    }

    #[test]
    fn corrupt_and_foreign_files_are_rejected() {
        let bytes = small().to_restart_bytes().unwrap();
        assert!(Simulation::from_restart_bytes(&bytes, "ok").is_ok());
        let mut flipped = bytes.clone();
        let last = flipped.len() - 1;
        flipped[last] ^= 1;
        let err = Simulation::from_restart_bytes(&flipped, "x.restart")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("x.restart") && err.contains("checksum"),
            "{err}"
        );
        let mut old = bytes.clone();
        old[16..20].copy_from_slice(&0u32.to_le_bytes());
        let err = Simulation::from_restart_bytes(&old, "old")
            .unwrap_err()
            .to_string();
        assert!(err.contains("version 0"), "{err}");
        let err = Simulation::from_restart_bytes(&bytes[..bytes.len() - 5], "cut")
            .unwrap_err()
            .to_string();
        assert!(err.contains("truncated"), "{err}");
        let err = Simulation::from_restart_bytes(b"hello world, this is text", "txt")
            .unwrap_err()
            .to_string();
        assert!(err.contains("not a rust-dem restart file"), "{err}");
    }

    #[test]
    fn mutated_files_are_rejected_by_name_without_a_panic() {
        use rand::{Rng, SeedableRng};
        let bytes = small().to_restart_bytes().unwrap();
        let mut random = rand_chacha::ChaCha8Rng::seed_from_u64(20261220);
        let mut rejected = 0;
        for case in 0..800 {
            let mut mutated = bytes.clone();
            let at = random.gen_range(0..bytes.len());
            match case % 4 {
                0 => mutated.truncate(at),
                1 => mutated[at] ^= 1 << random.gen_range(0..8),
                2 => {
                    for _ in 0..random.gen_range(1..16) {
                        let i = random.gen_range(0..bytes.len());
                        mutated[i] = random.gen();
                    }
                }
                _ => mutated.insert(at, random.gen()),
            }
            if mutated == bytes {
                continue;
            }
            let result =
                std::panic::catch_unwind(|| Simulation::from_restart_bytes(&mutated, "fuzz.bin"));
            let error = result
                .unwrap_or_else(|_| panic!("case {case}: a panic"))
                .err()
                .unwrap_or_else(|| panic!("case {case}: a changed file was accepted"));
            assert!(error.to_string().contains("fuzz.bin"), "{error}");
            rejected += 1;
        }
        assert!(rejected > 790, "{rejected}");
    }

    #[test]
    fn a_mutated_state_behind_a_valid_checksum_is_an_error_or_a_state_never_a_panic() {
        // What the checksum cannot catch (a file written by another program with a valid frame):
        // the decoder must fail cleanly or give a state, never abort the solver.
        use rand::{Rng, SeedableRng};
        let bytes = small().to_restart_bytes().unwrap();
        let payload = &bytes[HEADER_LENGTH..];
        let mut random = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for case in 0..400 {
            let mut mutated = payload.to_vec();
            let at = random.gen_range(0..payload.len());
            match case % 3 {
                0 => mutated.truncate(at),
                1 => mutated[at] = random.gen(),
                _ => {
                    // a length prefix gone huge
                    let end = (at + 8).min(mutated.len());
                    mutated[at..end].fill(0xff);
                }
            }
            let framed = frame_restart(RESTART_MAGIC, RESTART_VERSION, &mutated);
            let result =
                std::panic::catch_unwind(|| Simulation::from_restart_bytes(&framed, "fuzz.bin"));
            assert!(result.is_ok(), "case {case}: a panic");
        }
    }
}
