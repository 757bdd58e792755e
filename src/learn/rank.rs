//! The closeness ranking of eq. (2), computed for the leading ranks only.

use nalgebra::Vector4;

/// Scratch buffers of [`rank_closest`], reused across calls.
#[derive(Debug, Clone, Default)]
pub(crate) struct RankScratch {
    /// The sort keys in unit order.
    keys: Vec<u64>,
    /// The keys ordered by bucket, then sorted: the first `len` are the ranks.
    sorted: Vec<u64>,
    /// Bucket counts, then bucket starts.
    counts: Vec<u32>,
}

/// Most keys a bucket may hold before [`rank_closest`] falls back to a comparison sort (the
/// insertion sort inside a bucket is quadratic in its size).
const MAX_BUCKET: u32 = 32;

/// Sorts the units by `‖w_μ - u‖` (ties: lower index first) as far as the first `k` ranks
/// (`1 <= k <= w.len()`), writing the unit indices in rank order to `order`; returns how many
/// ranks were sorted (`>= k`; a few more when units tie with rank `k - 1` in the sort key).
///
/// The sort key is one `u64`: the bits of `‖w - u‖²` (which order like the value, as it is
/// `>= 0`) with the low bits replaced by the unit index, so all keys differ and every correct
/// sort gives the same order. Units whose squared distances agree in all but those low bits (a
/// relative difference below `2^-43` for `N <= 512`) get equal key prefixes; such runs are
/// re-sorted by the exact squared distance and index, so the result is the exact order of (2).
///
/// The keys are distributed over `N` to `2N` buckets by their leading bits (a counting sort:
/// `O(N)`), then the buckets that hold the first `k` ranks are sorted by insertion, which is
/// cheap because a bucket holds a few keys. Keys with equal prefixes fall in the same bucket.
/// When a bucket holds more than [`MAX_BUCKET`] keys (many units at nearly the same distance),
/// the keys are instead selected and sorted by comparison, `O(N + K log K)`.
#[inline(always)]
pub(crate) fn rank_closest(
    w: &[Vector4<f64>],
    u: &Vector4<f64>,
    k: usize,
    scratch: &mut RankScratch,
    order: &mut Vec<u32>,
) -> usize {
    let n = w.len();
    debug_assert!(k >= 1 && k <= n && n <= u32::MAX as usize + 1);
    let bits = usize::BITS - (n - 1).leading_zeros();
    let mask = (1u64 << bits) - 1;
    let RankScratch {
        keys,
        sorted,
        counts,
    } = scratch;
    keys.clear();
    keys.resize(n, 0);
    let (mut lo, mut hi) = (u64::MAX, 0u64);
    for ((key, wi), i) in keys.iter_mut().zip(w).zip(0u64..) {
        *key = ((wi - u).norm_squared().to_bits() & !mask) | i;
        lo = lo.min(*key);
        hi = hi.max(*key);
    }
    // Buckets: key >> shift, relative to the smallest key's; shift >= bits, so that keys with
    // equal prefixes share a bucket.
    let buckets_log2 = usize::BITS - n.leading_zeros();
    let spread = u64::BITS - ((hi >> bits) - (lo >> bits)).leading_zeros();
    let shift = bits + spread.saturating_sub(buckets_log2);
    let base = lo >> shift;
    let nb = ((hi >> shift) - base) as usize + 1;
    counts.clear();
    counts.resize(nb, 0);
    let mut crowded = false;
    let per_bucket = &mut counts[..];
    for &key in keys.iter() {
        let c = &mut per_bucket[((key >> shift) - base) as usize];
        *c += 1;
        crowded |= *c > MAX_BUCKET;
    }
    let len = if crowded {
        select_sorted(keys, k, mask, sorted)
    } else {
        // counts[b] becomes the start of bucket b; after the scatter, its end.
        let mut start = 0;
        for c in counts.iter_mut() {
            let count = *c;
            *c = start;
            start += count;
        }
        sorted.clear();
        sorted.resize(n, 0);
        let (out, ends) = (&mut sorted[..], &mut counts[..]);
        for &key in keys.iter() {
            let c = &mut ends[((key >> shift) - base) as usize];
            out[*c as usize] = key;
            *c += 1;
        }
        // The end of the bucket that holds rank k - 1.
        let end = counts[bucket_of(counts, k - 1)] as usize;
        insertion_sort(&mut sorted[..end]);
        let last = sorted[k - 1] & !mask;
        let mut len = k;
        while len < end && sorted[len] & !mask == last {
            len += 1;
        }
        len
    };
    let dist2 = |i: usize| (w[i] - u).norm_squared();
    let keys = &mut sorted[..len];
    // Exact order inside runs of equal key prefixes (rare: the distances are recomputed).
    let tied = keys.windows(2).any(|p| (p[0] ^ p[1]) & !mask == 0);
    let mut start = if tied { 0 } else { len };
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
    order.extend(keys.iter().map(|&key| (key & mask) as u32));
    len
}

/// The bucket that holds position `pos` of the bucket-ordered keys, given the bucket ends
/// `ends` (`ends[b]` = end of bucket `b`, non-decreasing, the last `>= pos + 1`): the first
/// bucket that ends beyond `pos`.
#[inline(always)]
fn bucket_of(ends: &[u32], pos: usize) -> usize {
    ends.partition_point(|&e| e as usize <= pos)
}

/// Insertion sort (the keys are already ordered by bucket, so each moves a few places).
#[inline(always)]
fn insertion_sort(v: &mut [u64]) {
    for i in 1..v.len() {
        let key = v[i];
        let mut j = i;
        while j > 0 && v[j - 1] > key {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = key;
    }
}

/// The comparison path: a partial selection of the `k` closest, those with a key prefix equal
/// to that of rank `k - 1` taken in too, then a sort of those; into `sorted`, returns their
/// number.
fn select_sorted(keys: &[u64], k: usize, mask: u64, sorted: &mut Vec<u64>) -> usize {
    let n = keys.len();
    sorted.clear();
    sorted.extend_from_slice(keys);
    let mut len = k;
    if k < n {
        sorted.select_nth_unstable(k - 1);
        // Units outside the selection whose key prefix equals that of rank k - 1 may be closer
        // in exact distance: take them in too.
        let last = sorted[k - 1] & !mask;
        for j in k..n {
            if sorted[j] & !mask == last {
                sorted.swap(len, j);
                len += 1;
            }
        }
        sorted[..len].sort_unstable();
    } else {
        sorted.sort_unstable();
    }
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
        let (mut scratch, mut order) = (RankScratch::default(), Vec::new());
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
                let len = rank_closest(&w, &u, k, &mut scratch, &mut order);
                assert!(len >= k && len <= n);
                assert_eq!(&order[..], &want[..len], "n={n} k={k}");
            }
        }
    }
    /// The ranking before the bucket sort (selection, then a sort of the selected), kept as the
    /// reference for the number of ranks returned.
    fn select_reference(w: &[Vector4<f64>], u: &Vector4<f64>, k: usize) -> usize {
        let n = w.len();
        let bits = usize::BITS - (n - 1).leading_zeros();
        let mask = (1u64 << bits) - 1;
        let keys: Vec<u64> = w
            .iter()
            .enumerate()
            .map(|(i, wi)| ((wi - u).norm_squared().to_bits() & !mask) | i as u64)
            .collect();
        let mut sorted = Vec::new();
        select_sorted(&keys, k, mask, &mut sorted)
    }

    #[test]
    fn learn_rank_bucket_sort_matches_full_sort() {
        // Units spread continuously (the bucket path), in clusters (crowded buckets: the
        // comparison path), and with duplicated positions (equal distances).
        let mut rng = ChaCha8Rng::seed_from_u64(15);
        let (mut scratch, mut order) = (RankScratch::default(), Vec::new());
        for n in [1, 2, 5, 31, 300, 513, 3000] {
            for case in 0..12 {
                let spread = [1e-3, 1.0, 300.0, 1e5][case % 4];
                let w: Vec<Vector4<f64>> = (0..n)
                    .map(|i| {
                        let c = if case >= 8 {
                            (i % 3) as f64 * 50.0
                        } else {
                            0.0
                        };
                        Vector4::from_fn(|_, _| c + spread * rng.random::<f64>())
                    })
                    .map(|v| {
                        if (4..8).contains(&case) {
                            (v * 0.5).map(f64::round)
                        } else {
                            v
                        }
                    })
                    .collect();
                let u = Vector4::from_fn(|_, _| spread * rng.random::<f64>());
                let want = reference(&w, &u);
                for k in [1, 2, n / 3 + 1, n / 2 + 1, n - 1, n] {
                    let k = k.clamp(1, n);
                    let len = rank_closest(&w, &u, k, &mut scratch, &mut order);
                    assert_eq!(len, select_reference(&w, &u, k), "n={n} case={case} k={k}");
                    assert_eq!(&order[..], &want[..len], "n={n} case={case} k={k}");
                }
            }
        }
    }
}
