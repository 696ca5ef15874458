//! Subsets of the candidates in order of cost, then size, then indices.
//!
//! Best-first over a tree of subsets of the candidates sorted by cost (positions in that
//! order, ascending): the children of `[.., p]` are `[.., p, p+1]` (extend) and
//! `[.., p+1]` (replace the last). Every subset has exactly one parent, so it appears once;
//! a child never comes before its parent in the order (cost, size, original indices), so the
//! heap pops subsets in that order without listing all 2^n first. Each pop pushes at most
//! two children, so after `k` designs the heap holds at most `k + 1`: with 10,000
//! candidates, a tree whose children add every larger index instead pushes thousands per pop
//! and runs out of memory within seconds.

use crate::pair::Design;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// One subset: its cost, size, original indices (sorted, for the order) and positions in
/// the cost-sorted order (for the children).
type Node = Reverse<(u64, usize, Vec<u32>, Vec<u32>)>;

pub struct CostOrder {
    /// Costs in ascending order, with each one's original index (a stable sort, so equal
    /// costs keep their original order).
    sorted: Vec<(u64, u32)>,
    heap: BinaryHeap<Node>,
}

impl CostOrder {
    pub fn new(costs: Vec<u64>) -> Self {
        let mut sorted: Vec<(u64, u32)> = costs
            .into_iter()
            .enumerate()
            .map(|(i, c)| (c, i as u32))
            .collect();
        sorted.sort_by_key(|&(c, _)| c);
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((0, 0, Vec::new(), Vec::new())));
        CostOrder { sorted, heap }
    }

    /// The bytes the next call to `next` may allocate: two children (index vectors one
    /// longer than the largest popped so far, bounded by the candidates) and, when the heap
    /// is full, its doubling.
    pub fn growth_bytes(&self) -> usize {
        let node = std::mem::size_of::<Node>();
        let ids = (self.sorted.len() + 1) * 2 * std::mem::size_of::<u32>();
        let heap = if self.heap.len() + 2 > self.heap.capacity() {
            (self.heap.capacity() * 2).max(8) * node
        } else {
            0
        };
        2 * ids.min(256) + heap
    }

    fn child(&self, cost: u64, positions: Vec<u32>) -> Node {
        let mut ids: Vec<u32> = positions
            .iter()
            .map(|&p| self.sorted[p as usize].1)
            .collect();
        ids.sort_unstable();
        Reverse((cost, positions.len(), ids, positions))
    }
}

impl Iterator for CostOrder {
    type Item = (Design, u64);
    fn next(&mut self) -> Option<(Design, u64)> {
        let Reverse((cost, _, ids, positions)) = self.heap.pop()?;
        let n = self.sorted.len();
        let next = positions.last().map_or(0, |&p| p as usize + 1);
        if next < n {
            let added = self.sorted[next].0;
            // Extend: add the next position.
            let mut extended = positions.clone();
            extended.push(next as u32);
            let node = self.child(cost.saturating_add(added), extended);
            self.heap.push(node);
            // Replace the last position with the next one (not for the empty set).
            if let Some(&last) = positions.last() {
                let mut replaced = positions;
                replaced.pop();
                replaced.push(next as u32);
                let c = cost - self.sorted[last as usize].0;
                let node = self.child(c.saturating_add(added), replaced);
                self.heap.push(node);
            }
        }
        Some((Design::new(ids), cost))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_subset_once_in_cost_then_size_order() {
        let costs = vec![2, 1, 0, 3];
        let seen: Vec<(Design, u64)> = CostOrder::new(costs.clone()).collect();
        assert_eq!(seen.len(), 16);
        let mut uniq: Vec<&Design> = seen.iter().map(|(d, _)| d).collect();
        uniq.sort();
        uniq.dedup();
        assert_eq!(uniq.len(), 16);
        for w in seen.windows(2) {
            assert!((w[0].1, w[0].0.len()) <= (w[1].1, w[1].0.len()), "{w:?}");
        }
        for (d, c) in &seen {
            assert_eq!(*c, d.ids().iter().map(|&i| costs[i as usize]).sum::<u64>());
        }
    }

    /// The order the old tree (children add every larger index) gave: cost, size, then the
    /// indices lexicographically, from sorting all 2^n subsets by hand.
    #[test]
    fn the_order_is_cost_size_then_indices() {
        let costs = vec![1, 0, 1, 2, 1];
        let mut all: Vec<(u64, usize, Vec<u32>)> = (0u32..32)
            .map(|mask| {
                let ids: Vec<u32> = (0..5).filter(|i| mask >> i & 1 == 1).collect();
                let c = ids.iter().map(|&i| costs[i as usize]).sum();
                (c, ids.len(), ids)
            })
            .collect();
        all.sort();
        let seen: Vec<(u64, usize, Vec<u32>)> = CostOrder::new(costs)
            .map(|(d, c)| (c, d.len(), d.ids().to_vec()))
            .collect();
        assert_eq!(seen, all);
    }

    /// 10,000 candidates: the heap stays small while designs are popped.
    #[test]
    fn the_heap_grows_by_at_most_two_per_design() {
        let mut order = CostOrder::new(vec![1; 10_000]);
        for _ in 0..20_000 {
            order.next();
        }
        assert!(order.heap.len() <= 20_001, "{}", order.heap.len());
    }
}
