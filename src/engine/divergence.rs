//! Exact MnGD and MxGD over two sets of final states (SPEC §2).
//!
//! States here are bitsets over the whole table F (static atoms included). No all-pairs loop
//! where it can be avoided: an intersection test answers MnGD = 0, and both searches sort one
//! side by popcount so that `| |s| - |t| |` (a lower bound on `|s Δ t|`) and `|s| + |t|`
//! (an upper bound) prune whole runs of pairs.

use super::bits;
use std::collections::HashMap;

/// Flat storage of `n` states of `words` words each.
#[derive(Clone, Debug, Default)]
pub struct StateSet {
    pub words: usize,
    pub data: Vec<u64>,
}

impl StateSet {
    pub fn new(words: usize) -> Self {
        StateSet {
            words,
            data: Vec::new(),
        }
    }
    pub fn len(&self) -> usize {
        self.data.len().checked_div(self.words).unwrap_or(0)
    }
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
    pub fn get(&self, i: usize) -> &[u64] {
        &self.data[i * self.words..(i + 1) * self.words]
    }
    pub fn push(&mut self, s: &[u64]) {
        self.data.extend_from_slice(s);
    }
}

/// Indices `(human, robot)` of a pair attaining the bound, and its value.
pub type Extreme = (usize, usize, u32);

fn by_popcount(set: &StateSet) -> Vec<(u32, usize)> {
    let mut v: Vec<(u32, usize)> = (0..set.len())
        .map(|i| (bits::count(set.get(i)), i))
        .collect();
    v.sort_unstable();
    v
}

/// `min |s Δ t|` over `s ∈ human`, `t ∈ robot`. `None` if either set is empty.
pub fn min_divergence(human: &StateSet, robot: &StateSet) -> Option<Extreme> {
    if human.is_empty() || robot.is_empty() {
        return None;
    }
    let robot_index: HashMap<&[u64], usize> = (0..robot.len()).map(|i| (robot.get(i), i)).collect();
    for h in 0..human.len() {
        if let Some(&r) = robot_index.get(human.get(h)) {
            return Some((h, r, 0));
        }
    }
    let sorted = by_popcount(robot);
    let mut best: Extreme = (0, 0, u32::MAX);
    for h in 0..human.len() {
        let s = human.get(h);
        let c = bits::count(s);
        // Start at robot states of similar size and walk outwards.
        let start = sorted.partition_point(|&(k, _)| k < c);
        let (mut lo, mut hi) = (start, start);
        loop {
            let down = lo.checked_sub(1).map(|i| (c - sorted[i].0, i));
            let up = sorted.get(hi).map(|&(k, _)| (k - c, hi));
            let (gap, i, is_up) = match (down, up) {
                (Some((gd, i)), Some((gu, j))) => {
                    if gd <= gu {
                        (gd, i, false)
                    } else {
                        (gu, j, true)
                    }
                }
                (Some((gd, i)), None) => (gd, i, false),
                (None, Some((gu, j))) => (gu, j, true),
                (None, None) => break,
            };
            if gap >= best.2 {
                break;
            }
            if is_up {
                hi += 1
            } else {
                lo -= 1
            }
            let r = sorted[i].1;
            let d = bits::distance_capped(s, robot.get(r), best.2);
            if d < best.2 || (d == best.2 && (h, r) < (best.0, best.1)) {
                best = (h, r, d);
            }
        }
        if best.2 == 1 {
            // Nothing below 1 exists: the intersection test ruled out 0.
            break;
        }
    }
    Some(best)
}

/// `max |s Δ t|` over `s ∈ human`, `t ∈ robot`. `None` if either set is empty.
pub fn max_divergence(human: &StateSet, robot: &StateSet, universe_bits: u32) -> Option<Extreme> {
    if human.is_empty() || robot.is_empty() {
        return None;
    }
    let sorted = by_popcount(robot);
    let mut best: Option<Extreme> = None;
    for h in 0..human.len() {
        let s = human.get(h);
        let c = bits::count(s);
        // |s Δ t| ≤ min(|s| + |t|, |F|); walk robot states from the largest.
        for &(k, r) in sorted.iter().rev() {
            let bound = (c + k).min(universe_bits);
            if best.is_some_and(|b| bound <= b.2) {
                break;
            }
            let d = bits::distance(s, robot.get(r));
            if best.is_none_or(|b| d > b.2) {
                best = Some((h, r, d));
            }
        }
        if best.is_some_and(|b| b.2 == universe_bits) {
            break;
        }
    }
    best
}

/// Whether state `s` is within `k` of every state of `b`.
pub fn within(s: &[u64], b: &StateSet, k: u32) -> bool {
    (0..b.len()).all(|j| bits::distance_capped(s, b.get(j), k + 1) <= k)
}

/// Whether every state of `a` is within `k` of every state of `b` (the larger bound, taken
/// between the two sets, is at most `k`).
pub fn all_within(a: &StateSet, b: &StateSet, k: u32) -> bool {
    (0..a.len()).all(|i| within(a.get(i), b, k))
}
