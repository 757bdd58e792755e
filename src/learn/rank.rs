//! The closeness ranking of eq. (2), computed for the leading ranks only.

use nalgebra::Vector4;

/// Sorts the units by `‖w_μ - u‖` (ties: lower index first) as far as the first `k` ranks
/// (`1 <= k <= w.len()`), writing the unit indices in rank order to `order`; returns how many
/// ranks were sorted (`>= k`; a few more when units tie with rank `k - 1` in the sort key).
/// `keys` is a scratch buffer, reused across calls.
///
/// Cost `O(N + K log K)`: a partial selection of the `K` closest, then a sort of those. The sort
/// key is one `u64`: the bits of `‖w - u‖²` (which order like the value, as it is `>= 0`) with
/// the low bits replaced by the unit index. Units whose squared distances agree in all but those
/// low bits (a relative difference below `2^-43` for `N <= 512`) get equal key prefixes; such
/// runs are re-sorted by the exact squared distance and index, so the result is the exact
/// order of (2).
#[inline(always)]
pub(crate) fn rank_closest(
    w: &[Vector4<f64>],
    u: &Vector4<f64>,
    k: usize,
    keys: &mut Vec<u64>,
    order: &mut Vec<u32>,
) -> usize {
    let n = w.len();
    debug_assert!(k >= 1 && k <= n && n <= u32::MAX as usize + 1);
    let bits = usize::BITS - (n - 1).leading_zeros();
    let mask = (1u64 << bits) - 1;
    let dist2 = |i: usize| (w[i] - u).norm_squared();
    keys.clear();
    keys.reserve(n);
    for (i, wi) in w.iter().enumerate() {
        keys.push(((wi - u).norm_squared().to_bits() & !mask) | i as u64);
    }
    let mut len = k;
    if k < n {
        keys.select_nth_unstable(k - 1);
        // Units outside the selection whose key prefix equals that of rank k - 1 may be closer
        // in exact distance: take them in too.
        let last = keys[k - 1] & !mask;
        for j in k..n {
            if keys[j] & !mask == last {
                keys.swap(len, j);
                len += 1;
            }
        }
        keys[..len].sort_unstable();
    } else {
        keys.sort_unstable();
    }
    // Exact order inside runs of equal key prefixes (rare: the distances are recomputed).
    let mut start = 0;
    while start < len {
        let prefix = keys[start] & !mask;
        let mut end = start + 1;
        while end < len && keys[end] & !mask == prefix {
            end += 1;
        }
        if end - start > 1 {
            keys[start..end]
                .sort_unstable_by_key(|&key| (dist2((key & mask) as usize).to_bits(), key & mask));
        }
        start = end;
    }
    order.clear();
    order.extend(keys[..len].iter().map(|&key| (key & mask) as u32));
    len
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The reference: a full sort by (exact squared distance, index).
    fn reference(w: &[Vector4<f64>], u: &Vector4<f64>) -> Vec<u32> {
        let mut all: Vec<(u64, u32)> = w
            .iter()
            .enumerate()
            .map(|(i, wi)| ((wi - u).norm_squared().to_bits(), i as u32))
            .collect();
        all.sort_unstable();
        all.into_iter().map(|(_, i)| i).collect()
    }

    #[test]
    fn learn_rank_prefix_is_exact_order_of_eq2() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let (mut keys, mut order) = (Vec::new(), Vec::new());
        for n in [1, 2, 3, 17, 300, 1000] {
            for trial in 0..20 {
                // Units on a coarse grid, so that many distances tie exactly, plus near-ties
                // that differ only in the lowest mantissa bits.
                let w: Vec<Vector4<f64>> = (0..n)
                    .map(|i| {
                        let mut v = Vector4::from_fn(|_, _| (rng.random::<f64>() * 4.0).floor());
                        if i % 3 == 0 {
                            v.x += f64::EPSILON * 4.0 * rng.random::<f64>();
                        }
                        v
                    })
                    .collect();
                let u = Vector4::from_fn(|_, _| (rng.random::<f64>() * 4.0).floor() + 0.5);
                let want = reference(&w, &u);
                let k = 1 + trial * n / 20;
                let len = rank_closest(&w, &u, k, &mut keys, &mut order);
                assert!(len >= k && len <= n);
                assert_eq!(&order[..], &want[..len], "n={n} k={k}");
            }
        }
    }
}
