//! Void fraction model `divided`: each particle is represented by 29 points of equal volume,
//! 1/29 of the particle each (paper section 2.4, after CFDEMcoupling's dividedVoidFraction).
//!
//! Point layout (our own derivation of the CFDEMcoupling layout): the centre, plus two shells of
//! 14 points each - 8 on the cube diagonals (+-1, +-1, +-1)/sqrt(3) and 6 on the axes. The sphere
//! is cut into the central ball (1/29 of the volume, radius (1/29)^(1/3) R) and two shells of
//! 14/29 each; each shell's points sit at the radius that halves that shell's volume, i.e.
//! r^3 = 8/29 R^3 (r = 0.6507 R) and r^3 = 22/29 R^3 (r = 0.9118 R). CFDEMcoupling uses
//! 0.6239 R and 0.9179 R; the difference is within the model's resolution.
//!
//! Weights: w_ij = (number of the particle's points in cell j) / 29. A satellite point outside the
//! mesh (a particle touching a wall) gives its share to the cell of the particle centre, so the
//! mapped volume is always the particle volume (CFDEMcoupling does the same). If the centre
//! itself is outside the mesh, the shares go equally to the satellites that are inside; if no point
//! is inside, the particle is reported in `MappingResult::unmapped_particles`.

use nalgebra::Vector3;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use super::super::coupling_error::CouplingResult;
use super::super::locate::CellLocator;
use super::super::mesh::FoamMesh;
use super::input_check::check_particles;
use super::mapping_result::{sphere_volume, MappingResult};
use super::particle_cell_weights::ParticleCellWeights;

/// Number of points per particle, centre included.
pub const POINTS_PER_PARTICLE: usize = 29;

/// The 28 satellite offsets for a unit radius, inner shell first.
pub fn unit_satellite_offsets() -> [Vector3<f64>; POINTS_PER_PARTICLE - 1] {
    let shells = [(8.0_f64 / 29.0).cbrt(), (22.0_f64 / 29.0).cbrt()];
    let diagonal = 1.0 / 3.0_f64.sqrt();
    let mut offsets = [Vector3::zeros(); POINTS_PER_PARTICLE - 1];
    let mut index = 0;
    for radius in shells {
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    offsets[index] = radius * diagonal * Vector3::new(sx, sy, sz);
                    index += 1;
                }
            }
        }
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let mut offset = Vector3::zeros();
                offset[axis] = sign * radius;
                offsets[index] = offset;
                index += 1;
            }
        }
    }
    offsets
}

fn particle_pairs(
    mesh: &FoamMesh,
    locator: &CellLocator,
    offsets: &[Vector3<f64>],
    position: &Vector3<f64>,
    radius: f64,
    hint: Option<usize>,
) -> (Option<usize>, Vec<(usize, f64)>) {
    let share = 1.0 / POINTS_PER_PARTICLE as f64;
    let centre_cell = locator.locate(mesh, position, hint);
    let mut found: Vec<usize> = Vec::with_capacity(POINTS_PER_PARTICLE);
    let walk_start = centre_cell.or(hint);
    for offset in offsets {
        if let Some(cell) = locator.locate(mesh, &(position + radius * offset), walk_start) {
            found.push(cell);
        }
    }
    let mut pairs = Vec::with_capacity(POINTS_PER_PARTICLE);
    match centre_cell {
        Some(centre) => {
            let missing = offsets.len() - found.len();
            pairs.push((centre, share * (1 + missing) as f64));
            pairs.extend(found.iter().map(|&cell| (cell, share)));
        }
        None if !found.is_empty() => {
            let each = 1.0 / found.len() as f64;
            pairs.extend(found.iter().map(|&cell| (cell, each)));
        }
        None => {}
    }
    (centre_cell, pairs)
}

/// Maps particles (centres `positions` in m, `radii` in m) with the `divided` model. `hints` are
/// the particles' cells from the previous step (empty slice when unknown).
pub fn map_divided(
    mesh: &FoamMesh,
    locator: &CellLocator,
    positions: &[Vector3<f64>],
    radii: &[f64],
    hints: &[Option<usize>],
) -> CouplingResult<MappingResult> {
    check_particles(positions, radii, hints)?;
    let offsets = unit_satellite_offsets();
    let hint_of = |index: usize| hints.get(index).copied().flatten();
    let compute = |index: usize| particle_pairs(mesh, locator, &offsets, &positions[index], radii[index], hint_of(index));
    #[cfg(feature = "parallel")]
    let per_particle: Vec<(Option<usize>, Vec<(usize, f64)>)> =
        (0..positions.len()).into_par_iter().with_min_len(256).map(compute).collect();
    #[cfg(not(feature = "parallel"))]
    let per_particle: Vec<(Option<usize>, Vec<(usize, f64)>)> = (0..positions.len()).map(compute).collect();

    let mut weights = ParticleCellWeights::new();
    let mut centre_cells = Vec::with_capacity(positions.len());
    let mut unmapped_particles = Vec::new();
    let mut unmapped_volume = 0.0;
    for (particle, (centre_cell, mut pairs)) in per_particle.into_iter().enumerate() {
        centre_cells.push(centre_cell);
        if pairs.is_empty() {
            unmapped_particles.push(particle);
            unmapped_volume += sphere_volume(radii[particle]);
        }
        weights.push_particle(&mut pairs);
    }
    let volumes: Vec<f64> = radii.iter().map(|&radius| sphere_volume(radius)).collect();
    let solid_volume = weights.scatter(&volumes, mesh.n_cells());
    Ok(MappingResult { weights, centre_cells, solid_volume, unmapped_particles, unmapped_volume })
}
