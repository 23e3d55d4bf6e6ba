//! Stable sorting by float keys through one shared sort.
//!
//! Every `sort_by` with its own closure is a separate copy of the standard library's
//! stable sort (about 6 KiB of WASM each; the browser module had a dozen). Here the keys
//! are taken out into `([f64; 2], index)` pairs and sorted by one non-generic function,
//! in `f64::total_cmp` order with the index breaking ties (so the order is the stable
//! one), and the permutation is applied in place; only that small remainder is generic.

use std::cmp::Ordering;

type Keyed = ([f64; 2], u32);

fn keyed_order(a: &Keyed, b: &Keyed) -> Ordering {
    a.0[0].total_cmp(&b.0[0]).then(a.0[1].total_cmp(&b.0[1])).then(a.1.cmp(&b.1))
}

/// The positions of `keys` in ascending order (stable), unless they are in order already.
#[inline(never)]
fn sorted_positions(mut keys: Vec<Keyed>) -> Option<Vec<u32>> {
    if keys.windows(2).all(|w| keyed_order(&w[0], &w[1]) != Ordering::Greater) {
        return None;
    }
    keys.sort_unstable_by(keyed_order);
    Some(keys.into_iter().map(|(_, i)| i).collect())
}

/// Stable sort of `items` by two float keys, compared lexicographically in
/// `f64::total_cmp` order.
pub fn sort_by_keys<T>(items: &mut [T], key: impl Fn(&T) -> [f64; 2]) {
    assert!(items.len() <= u32::MAX as usize, "sorting more than 2^32 items");
    let keys = items.iter().enumerate().map(|(i, x)| (key(x), i as u32)).collect();
    let Some(order) = sorted_positions(keys) else { return };
    // Item `order[j]` goes to position `j`: follow each cycle once, swapping along it.
    let mut placed = vec![false; items.len()];
    for start in 0..items.len() {
        if placed[start] {
            continue;
        }
        let mut j = start;
        loop {
            placed[j] = true;
            let k = order[j] as usize;
            if k == start {
                break;
            }
            items.swap(j, k);
            j = k;
        }
    }
}

/// Stable sort of `items` by one float key in `f64::total_cmp` order.
pub fn sort_by_key<T>(items: &mut [T], key: impl Fn(&T) -> f64) {
    sort_by_keys(items, |x| [key(x), 0.0]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The same order as the standard library's stable sort, ties and signed zeros included.
        #[test]
        fn matches_std_stable_sort(raw in prop::collection::vec((0u8..6, 0u8..4, any::<u16>()), 0..200)) {
            let items: Vec<(f64, f64, u16)> = raw
                .iter()
                .map(|&(a, b, tag)| (if a == 5 { -0.0 } else { a as f64 * 0.5 - 1.0 }, b as f64, tag))
                .collect();
            let mut want = items.clone();
            want.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1)));
            let mut got = items.clone();
            sort_by_keys(&mut got, |x| [x.0, x.1]);
            prop_assert_eq!(&got, &want);
            let mut want1 = items.clone();
            want1.sort_by(|p, q| q.1.total_cmp(&p.1));
            let mut got1 = items;
            sort_by_key(&mut got1, |x| -x.1);
            prop_assert_eq!(got1, want1);
        }
    }

    #[test]
    fn sorts_items_that_are_not_copy() {
        let mut v: Vec<String> = ["pear", "fig", "apple", "kiwi"].iter().map(|s| s.to_string()).collect();
        sort_by_key(&mut v, |s| s.len() as f64);
        assert_eq!(v, ["fig", "pear", "kiwi", "apple"]);
    }
}
