//! Successor generation: which actions apply in a state, without testing every action.
//!
//! Each action is filed under one of its positive preconditions, the one the fewest actions
//! require (in Blocksworld `(on a b)` for `unstack a b`, not `(handempty)`). A state then
//! tests only the actions filed under its true atoms, plus those with no positive
//! precondition. On the paper's Blocksworld pairs this tests about a tenth of the actions.

use super::bits;
use super::task::MaskAction;

#[derive(Clone, Debug, Default)]
pub struct SuccessorGenerator {
    /// Per state variable: indices into the task's actions filed under it.
    by_var: Vec<Vec<u32>>,
    /// Actions with no positive precondition over the state variables.
    always: Vec<u32>,
    /// Per action, its positive then its negative precondition words, side by side: the test
    /// reads one short run of memory instead of two vectors elsewhere on the heap.
    pre: Vec<u64>,
    words: usize,
}

impl SuccessorGenerator {
    pub fn new(num_vars: usize, actions: &[MaskAction]) -> Self {
        let mut uses = vec![0usize; num_vars];
        for a in actions {
            for v in bits::ones(&a.pre_pos) {
                uses[v] += 1;
            }
        }
        let mut by_var = vec![Vec::new(); num_vars];
        let mut always = Vec::new();
        for (i, a) in actions.iter().enumerate() {
            match bits::ones(&a.pre_pos).min_by_key(|&v| (uses[v], v)) {
                Some(v) => by_var[v].push(i as u32),
                None => always.push(i as u32),
            }
        }
        let words = actions.first().map_or(1, |a| a.pre_pos.len());
        let pre = actions
            .iter()
            .flat_map(|a| a.pre_pos.iter().chain(&a.pre_neg).copied())
            .collect();
        SuccessorGenerator {
            by_var,
            always,
            pre,
            words,
        }
    }

    /// The indices (into the task's actions) of the actions applicable in `state`, ascending,
    /// so that successors come in the order a scan of every action would give them.
    pub fn applicable(&self, state: &[u64], out: &mut Vec<u32>) {
        match self.words {
            1 => self.collect::<1>(state, out),
            2 => self.collect::<2>(state, out),
            _ => self.collect::<0>(state, out),
        }
    }

    /// `W` is the state's width in words when it is small enough to unroll, else 0.
    fn collect<const W: usize>(&self, state: &[u64], out: &mut Vec<u32>) {
        out.clear();
        let w = if W == 0 { self.words } else { W };
        let candidates = bits::ones(state)
            .filter_map(|v| self.by_var.get(v))
            .flatten()
            .chain(&self.always);
        for &i in candidates {
            let base = i as usize * 2 * w;
            let (pos, neg) = self.pre[base..base + 2 * w].split_at(w);
            if (0..w).all(|k| state[k] & pos[k] == pos[k] && state[k] & neg[k] == 0) {
                out.push(i);
            }
        }
        out.sort_unstable();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::task::StateTask;

    /// The generator returns exactly what a scan of every action returns, on random actions
    /// over 1, 2 and 3 words (some with no positive precondition) and random states.
    #[test]
    fn matches_a_scan_of_every_action() {
        let mut next = crate::engine::bits::xorshift(0x2545_f491_4f6c_dd1du64);
        for vars in [5usize, 64, 100, 150] {
            let words = bits::words_for(vars);
            let mut random_mask = |k: usize| {
                let mut m = vec![0u64; words];
                for _ in 0..k {
                    bits::set(&mut m, (next() % vars as u64) as usize);
                }
                m
            };
            let actions: Vec<MaskAction> = (0..200u32)
                .map(|i| MaskAction {
                    index: i,
                    cost: 1,
                    pre_pos: random_mask(i as usize % 4),
                    pre_neg: random_mask(i as usize % 3),
                    add: vec![0; words],
                    del: vec![0; words],
                    cond: Vec::new(),
                })
                .collect();
            let successors = SuccessorGenerator::new(vars, &actions);
            let mut out = Vec::new();
            for density in [2usize, vars / 2, vars] {
                for _ in 0..200 {
                    let state = random_mask(density);
                    successors.applicable(&state, &mut out);
                    let scan: Vec<u32> = (0..actions.len() as u32)
                        .filter(|&i| StateTask::applicable(&actions[i as usize], &state))
                        .collect();
                    assert_eq!(out, scan, "{vars} variables");
                }
            }
        }
    }
}
