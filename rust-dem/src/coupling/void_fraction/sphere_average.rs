//! The void fraction around a particle, averaged over a sphere of a few particle diameters: what
//! the drag correlations mean by "the" void fraction.
//!
//! Drag correlations (Di Felice, Beetstra, Gidaspow) were fitted to the mean void fraction of a
//! suspension, averaged over a volume holding many particles. On cells of a few diameters the
//! particle's cell value is such an average. On cells of the particle's size or smaller it is not:
//! the particle's own volume fills most of the cells it maps into, so a lone sphere in clear fluid
//! "sees" eps of 0.5 or less and its drag is several times too large (a 2 mm sphere on 1 mm cells
//! settles 30 % too slowly). The average over a sphere of radius R around the particle's centre
//! weighs the particle's own volume V_p by V_p / (4/3 pi R^3) whatever the cell size: 0.5 % for
//! R = 3 d, so a lone sphere sees eps >= 0.995 and a particle in a bed the bed's void fraction.
//!
//! Weights: cell j of volume V_j, size h_j = V_j^(1/3), centre at distance r_j, counts with
//! w_j = clamp((R - r_j) / h_j + 1/2, 0, 1), the part of the cell inside the sphere if the sphere's
//! surface were flat across the cell. The weights change continuously as the particle moves (no
//! jump when a cell centre crosses the surface), sum to the sphere's volume to within a cell layer,
//! and, for a sphere smaller than the cells, reduce to the cells nearest the centre. Near walls the
//! sphere is cut by the wall and the average is over the fluid part of it.
//!
//! Search: cell centres binned on a uniform grid of about one cell per bin; a query visits the
//! bins of the sphere's bounding box (about (2R / h)^3 of them).

use nalgebra::Vector3;

use super::super::mesh::FoamMesh;

/// The cells of a mesh, binned by centre, for averages over spheres.
#[derive(Debug, Clone)]
pub struct SphereAverage {
    centres: Vec<Vector3<f64>>,
    volumes: Vec<f64>,
    sizes: Vec<f64>,
    largest_size: f64,
    origin: Vector3<f64>,
    bin_size: f64,
    dims: [usize; 3],
    bin_offsets: Vec<usize>,
    bin_cells: Vec<u32>,
}

impl SphereAverage {
    /// Bins the cell centres of `mesh`.
    pub fn new(mesh: &FoamMesh) -> Self {
        let centres = mesh.cell_centres().to_vec();
        let volumes = mesh.cell_volumes().to_vec();
        let sizes: Vec<f64> = volumes.iter().map(|v| v.max(0.0).cbrt()).collect();
        let largest_size = sizes.iter().cloned().fold(0.0, f64::max);
        let mut low = Vector3::repeat(f64::MAX);
        let mut high = Vector3::repeat(f64::MIN);
        for centre in &centres {
            low = low.inf(centre);
            high = high.sup(centre);
        }
        if centres.is_empty() {
            low = Vector3::zeros();
            high = Vector3::zeros();
        }
        let mean_size = if centres.is_empty() {
            1.0
        } else {
            sizes.iter().sum::<f64>() / centres.len() as f64
        };
        let bin_size = mean_size.max(f64::MIN_POSITIVE);
        let mut dims = [1usize; 3];
        for (axis, dim) in dims.iter_mut().enumerate() {
            *dim = (((high[axis] - low[axis]) / bin_size).floor() as usize + 1).clamp(1, 1 << 10);
        }
        let mut average = Self {
            centres,
            volumes,
            sizes,
            largest_size,
            origin: low,
            bin_size,
            dims,
            bin_offsets: Vec::new(),
            bin_cells: Vec::new(),
        };
        let n_bins = dims[0] * dims[1] * dims[2];
        let mut offsets = vec![0usize; n_bins + 1];
        let bins: Vec<usize> = average
            .centres
            .iter()
            .map(|centre| average.bin_of(centre))
            .collect();
        for &bin in &bins {
            offsets[bin + 1] += 1;
        }
        for bin in 0..n_bins {
            offsets[bin + 1] += offsets[bin];
        }
        let mut fill = offsets.clone();
        let mut cells = vec![0u32; bins.len()];
        for (cell, &bin) in bins.iter().enumerate() {
            cells[fill[bin]] = cell as u32;
            fill[bin] += 1;
        }
        average.bin_offsets = offsets;
        average.bin_cells = cells;
        average
    }

    fn coordinate(&self, value: f64, axis: usize) -> usize {
        let scaled = (value - self.origin[axis]) / self.bin_size;
        if scaled <= 0.0 {
            0
        } else {
            (scaled as usize).min(self.dims[axis] - 1)
        }
    }

    fn bin_of(&self, point: &Vector3<f64>) -> usize {
        self.coordinate(point.x, 0)
            + self.dims[0]
                * (self.coordinate(point.y, 1) + self.dims[1] * self.coordinate(point.z, 2))
    }

    /// The volume-weighted average of `field` (one value per cell) over the sphere of `radius`
    /// around `centre`; None when no cell lies within it (a point outside the mesh).
    pub fn average(&self, centre: &Vector3<f64>, radius: f64, field: &[f64]) -> Option<f64> {
        let reach = radius + 0.5 * self.largest_size;
        let low: Vec<usize> = (0..3)
            .map(|a| self.coordinate(centre[a] - reach, a))
            .collect();
        let high: Vec<usize> = (0..3)
            .map(|a| self.coordinate(centre[a] + reach, a))
            .collect();
        let (mut sum, mut volume) = (0.0, 0.0);
        for k in low[2]..=high[2] {
            for j in low[1]..=high[1] {
                for i in low[0]..=high[0] {
                    let bin = i + self.dims[0] * (j + self.dims[1] * k);
                    for &cell in &self.bin_cells[self.bin_offsets[bin]..self.bin_offsets[bin + 1]] {
                        let cell = cell as usize;
                        let distance = (self.centres[cell] - centre).norm();
                        let weight = ((radius - distance) / self.sizes[cell] + 0.5).clamp(0.0, 1.0);
                        if weight > 0.0 {
                            sum += weight * self.volumes[cell] * field[cell];
                            volume += weight * self.volumes[cell];
                        }
                    }
                }
            }
        }
        (volume > 0.0).then(|| sum / volume)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::mesh_builder::{box_mesh, BoxMeshSpec};

    /// A box of n^3 cubic cells of size h.
    fn cube(n: usize, h: f64) -> FoamMesh {
        box_mesh(&BoxMeshSpec::regular(
            [n, n, n],
            Vector3::zeros(),
            Vector3::repeat(n as f64 * h),
        ))
        .unwrap()
    }

    #[test]
    fn a_uniform_field_averages_to_itself_and_the_weights_fill_the_sphere() {
        let h = 1.0e-3;
        let mesh = cube(20, h);
        let average = SphereAverage::new(&mesh);
        let centre = Vector3::repeat(10.3e-3);
        assert!((average.average(&centre, 3.0e-3, &vec![0.7; 8000]).unwrap() - 0.7).abs() < 1e-14);
        // The weights' volume is the sphere's to within a few per cent at R = 3 h (a ramp one
        // cell wide across a curved surface).
        let sphere = 4.0 / 3.0 * std::f64::consts::PI * 27.0e-9;
        let weighted = (0..mesh.n_cells())
            .map(|c| {
                let r = (mesh.cell_centres()[c] - centre).norm();
                ((3.0e-3 - r) / h + 0.5).clamp(0.0, 1.0) * mesh.cell_volumes()[c]
            })
            .sum::<f64>();
        assert!(
            (weighted / sphere - 1.0).abs() < 0.03,
            "{}",
            weighted / sphere
        );
    }

    #[test]
    fn a_lone_particle_weighs_its_own_volume_by_the_sphere_volume() {
        // A 1 mm particle mapped into one cell (centre mapping), on cells of 0.5 and 1 mm: the
        // average over a sphere of R = 3 mm holds V_p / V_sphere of solid, whatever the cell size
        // (the weights' volume is the sphere's to a few per cent).
        for (n, h) in [(24usize, 0.5e-3), (12, 1.0e-3)] {
            let mesh = cube(n, h);
            let average = SphereAverage::new(&mesh);
            let centre = Vector3::repeat(n as f64 * h / 2.0 + 0.5 * h);
            let own = mesh
                .cell_centres()
                .iter()
                .position(|c| (c - centre).norm() < 1e-12)
                .unwrap();
            let v_p = std::f64::consts::PI / 6.0 * 1.0e-9; // d = 1 mm
            let mut eps = vec![1.0; mesh.n_cells()];
            eps[own] = 1.0 - v_p / mesh.cell_volumes()[own];
            let radius = 3.0e-3;
            let seen = average.average(&centre, radius, &eps).unwrap();
            let expected = 1.0 - v_p / (4.0 / 3.0 * std::f64::consts::PI * radius.powi(3));
            assert!(
                ((1.0 - seen) / (1.0 - expected) - 1.0).abs() < 0.05,
                "h {h}: {seen} against {expected}"
            );
        }
    }

    #[test]
    fn the_average_is_continuous_as_the_centre_moves() {
        // A centre moved in steps of 0.02 cells through a varying field: the average changes
        // smoothly, its second differences far below its first. With an in-or-out test on the
        // cell centres a cell entering the sphere would jump the average by about
        // V_cell / V_sphere of the field's range (1/65 here), larger than a step's change.
        let mesh = cube(16, 1.0e-3);
        let average = SphereAverage::new(&mesh);
        let field: Vec<f64> = mesh
            .cell_centres()
            .iter()
            .map(|c| (c.x * 1e3).sin())
            .collect();
        let values: Vec<f64> = (0..200)
            .map(|step| {
                let centre = Vector3::new(6.0e-3 + step as f64 * 2.0e-5, 8.1e-3, 7.9e-3);
                average.average(&centre, 2.5e-3, &field).unwrap()
            })
            .collect();
        let first: Vec<f64> = values.windows(2).map(|w| w[1] - w[0]).collect();
        let second = first
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max);
        let largest_first = first.iter().map(|d| d.abs()).fold(0.0, f64::max);
        assert!(
            second < 0.1 * largest_first,
            "second differences {second}, first {largest_first}"
        );
    }

    #[test]
    fn a_point_outside_the_mesh_has_no_average() {
        let mesh = cube(4, 1.0e-3);
        let average = SphereAverage::new(&mesh);
        assert_eq!(
            average.average(&Vector3::repeat(1.0), 1.0e-3, &[1.0; 64]),
            None
        );
    }
}
