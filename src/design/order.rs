//! Subsets of the candidates in order of cost, then size, then indices.
//!
//! Best-first over a tree in which each subset's children add one index above its largest:
//! every subset appears once, and with non-negative costs a child never costs less than its
//! parent, so the heap pops subsets in cost order without listing all 2^n first.

use crate::pair::Design;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

pub struct CostOrder {
    costs: Vec<u64>,
    heap: BinaryHeap<Reverse<(u64, usize, Vec<u32>)>>,
}

impl CostOrder {
    pub fn new(costs: Vec<u64>) -> Self {
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((0, 0, Vec::new())));
        CostOrder { costs, heap }
    }
}

impl Iterator for CostOrder {
    type Item = (Design, u64);
    fn next(&mut self) -> Option<(Design, u64)> {
        let Reverse((cost, size, ids)) = self.heap.pop()?;
        let from = ids.last().map_or(0, |&l| l as usize + 1);
        for i in from..self.costs.len() {
            let mut child = ids.clone();
            child.push(i as u32);
            self.heap
                .push(Reverse((cost + self.costs[i], size + 1, child)));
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
}
