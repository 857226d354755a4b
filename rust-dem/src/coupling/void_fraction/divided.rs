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

/// Shell radii of the satellites for a unit particle radius (see the module docs).
fn shell_radii() -> [f64; 2] {
    [(8.0_f64 / 29.0).cbrt(), (22.0_f64 / 29.0).cbrt()]
}

/// Inside test of all 28 satellites against the centre cell at once (star cells, see `locate`).
/// Returns, per satellite, `None` when it is inside, else the face it is furthest beyond (where a
/// search continues), plus whether the cell is convex (if not, a point beyond a plane may still
/// be in the cell and is searched from the centre cell itself).
/// Uses the layout's symmetry: per plane, the projections of the 14 unit directions are
/// +-n_x, +-n_y, +-n_z and (+-n_x +-n_y +-n_z)/sqrt(3), so each plane costs one dot product and
/// 28 multiply-adds. Same tolerance as the point test (1e-15 m); the result can differ from
/// testing each point only for points within round-off (1e-16 relative) of a plane.
fn satellites_in_convex_cell(
    locator: &CellLocator,
    mesh: &FoamMesh,
    cell: usize,
    position: &Vector3<f64>,
    shells: [f64; 2],
) -> Option<([Option<usize>; POINTS_PER_PARTICLE - 1], bool)> {
    const SMALL: f64 = 1e-15;
    let diagonal = 1.0 / 3.0_f64.sqrt();
    let mut exit_face = [None; POINTS_PER_PARTICLE - 1];
    let mut violation = [SMALL; POINTS_PER_PARTICLE - 1];
    let convex = locator.for_each_boundary_plane(mesh, cell, |face, base, normal| {
        let distance = (position - base).dot(&normal);
        let mut projections = [0.0; 14];
        let mut index = 0;
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    projections[index] = diagonal * (sx * normal.x + sy * normal.y + sz * normal.z);
                    index += 1;
                }
            }
        }
        for axis in 0..3 {
            projections[index] = -normal[axis];
            projections[index + 1] = normal[axis];
            index += 2;
        }
        for (shell, shell_radius) in shells.iter().enumerate() {
            for (direction, projection) in projections.iter().enumerate() {
                let satellite = 14 * shell + direction;
                let beyond = distance + shell_radius * projection;
                if beyond > violation[satellite] {
                    violation[satellite] = beyond;
                    exit_face[satellite] = Some(face);
                }
            }
        }
    });
    convex.map(|convex| (exit_face, convex))
}

/// The 28 satellite offsets for a unit radius, inner shell first.
pub fn unit_satellite_offsets() -> [Vector3<f64>; POINTS_PER_PARTICLE - 1] {
    let shells = shell_radii();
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

/// A particle's centre cell and its (cell, weight) pairs.
type ParticlePairs = (Option<usize>, Vec<(usize, f64)>);

fn particle_pairs(
    mesh: &FoamMesh,
    locator: &CellLocator,
    offsets: &[Vector3<f64>],
    shells: [f64; 2],
    position: &Vector3<f64>,
    radius: f64,
    hint: Option<usize>,
) -> ParticlePairs {
    let share = 1.0 / POINTS_PER_PARTICLE as f64;
    let centre_cell = locator.locate(mesh, position, hint);
    let exits = centre_cell.and_then(|cell| satellites_in_convex_cell(locator, mesh, cell, position, [radius * shells[0], radius * shells[1]]));
    // Points per cell, few distinct cells: a short list beats sorting 29 entries.
    let mut counts: Vec<(usize, u32)> = Vec::with_capacity(8);
    let mut add = |cell: usize| match counts.iter_mut().find(|(known, _)| *known == cell) {
        Some((_, count)) => *count += 1,
        None => counts.push((cell, 1)),
    };
    let mut n_found = 0u32;
    for (index, offset) in offsets.iter().enumerate() {
        let start = match (&exits, centre_cell) {
            (Some((exits, convex)), Some(centre)) => match exits[index] {
                None => {
                    add(centre);
                    n_found += 1;
                    continue;
                }
                // Continue the search in the cell across the face the point is furthest beyond.
                Some(face) if *convex && face < mesh.n_internal_faces() => {
                    let owner = mesh.owner()[face];
                    Some(if owner == centre { mesh.neighbour()[face] } else { owner })
                }
                Some(_) => Some(centre),
            },
            _ => centre_cell.or(hint),
        };
        if let Some(cell) = locator.locate(mesh, &(position + radius * offset), start) {
            add(cell);
            n_found += 1;
        }
    }
    let mut pairs = Vec::with_capacity(counts.len() + 1);
    match centre_cell {
        Some(centre) => {
            // Shares of satellites outside the mesh go to the centre cell.
            let missing = offsets.len() as u32 - n_found;
            pairs.push((centre, share * (1 + missing) as f64));
            pairs.extend(counts.iter().map(|&(cell, count)| (cell, share * count as f64)));
        }
        None if n_found > 0 => {
            let each = 1.0 / n_found as f64;
            pairs.extend(counts.iter().map(|&(cell, count)| (cell, each * count as f64)));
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
    let shells = shell_radii();
    let compute = |index: usize| particle_pairs(mesh, locator, &offsets, shells, &positions[index], radii[index], hint_of(index));
    #[cfg(feature = "parallel")]
    let per_particle: Vec<ParticlePairs> =
        (0..positions.len()).into_par_iter().with_min_len(256).map(compute).collect();
    #[cfg(not(feature = "parallel"))]
    let per_particle: Vec<ParticlePairs> = (0..positions.len()).map(compute).collect();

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
