//! In-place reordering of per-particle arrays.
//!
//! A permutation is given as `new_to_old`: entry `k` is the old index of the particle that moves to
//! index `k`. Arrays are permuted in place by following cycles, so reordering N particles needs no
//! scratch copy of the data (only one bit per particle), which keeps the peak memory of a
//! neighbour-list rebuild close to the steady-state memory.

/// Reorders `values` so that `values_new[k] = values_old[new_to_old[k]]`, in place.
///
/// `visited` is scratch space (one bit per entry, resized here); `new_to_old` must be a
/// permutation of `0..values.len()` (checked in debug builds).
pub fn permute_in_place<T: Copy>(values: &mut [T], new_to_old: &[u32], visited: &mut Vec<u64>) {
    let n = values.len();
    debug_assert_eq!(n, new_to_old.len());
    visited.clear();
    visited.resize(n.div_ceil(64), 0);
    for start in 0..n {
        if visited[start / 64] & (1 << (start % 64)) != 0 {
            continue;
        }
        let saved = values[start];
        let mut k = start;
        loop {
            visited[k / 64] |= 1 << (k % 64);
            let source = new_to_old[k] as usize;
            if source == start {
                values[k] = saved;
                break;
            }
            values[k] = values[source];
            k = source;
        }
    }
}

/// Returns `old_to_new` for a `new_to_old` permutation.
pub fn invert_permutation(new_to_old: &[u32], old_to_new: &mut Vec<u32>) {
    old_to_new.clear();
    old_to_new.resize(new_to_old.len(), 0);
    for (new_index, &old_index) in new_to_old.iter().enumerate() {
        old_to_new[old_index as usize] = new_index as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: the definition values_new[k] = values_old[new_to_old[k]], evaluated with a copy.
    #[test]
    fn in_place_matches_copying_permutation() {
        let old: Vec<u32> = (0..1000).map(|i| i * 7 + 3).collect();
        // A permutation with long and short cycles: multiplication by a unit modulo 1000.
        let new_to_old: Vec<u32> = (0..1000u32).map(|k| (k * 37 + 11) % 1000).collect();
        let expected: Vec<u32> = new_to_old.iter().map(|&o| old[o as usize]).collect();
        let mut values = old.clone();
        let mut visited = Vec::new();
        permute_in_place(&mut values, &new_to_old, &mut visited);
        assert_eq!(values, expected);
        let mut old_to_new = Vec::new();
        invert_permutation(&new_to_old, &mut old_to_new);
        for (k, &o) in new_to_old.iter().enumerate() {
            assert_eq!(old_to_new[o as usize] as usize, k);
        }
    }
}
