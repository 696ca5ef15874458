//! Where each finite-domain variable lives among the BDD variables.
//!
//! A finite-domain variable is a mutex group of state variables (value 0 for "none", `k` for
//! its `k`-th atom) or a single state variable outside every group (value 1 for true). It
//! takes `⌈log₂(n + 1)⌉` BDD variables for `n` atoms, as in Gamer and SymK, instead of one per
//! atom. Each BDD variable has a primed copy right after it: transition relations relate a
//! state (unprimed) to its successor (primed), and because the copy is adjacent, renaming the
//! primed variables of an image back to unprimed keeps the order. For the fixpoint over every
//! design at once, one variable per candidate modification comes first.
//!
//! The finite-domain variables are ordered after the causal graph, as Gamer orders them:
//! variables that occur in one action (a precondition and an effect, or two effects) are
//! kept close, by minimising the sum over such pairs of the squared distance between them.

use super::super::bits;
use biodivine_lib_bdd::{Bdd, BddVariable, BddVariableSet};

/// One finite-domain variable.
#[derive(Clone, Debug)]
pub struct FdVar {
    /// Its state variables: value `k` is `atoms[k - 1]`.
    pub atoms: Vec<u32>,
    /// Its bits' levels, least significant first; level `l` is BDD variable `2l` unprimed
    /// and `2l + 1` primed.
    pub levels: Vec<usize>,
}

/// The layout of one task's states over BDD variables.
#[derive(Clone, Debug)]
pub struct Layout {
    pub vars: BddVariableSet,
    pub fd: Vec<FdVar>,
    /// Per state variable: its finite-domain variable and value.
    pub place: Vec<(u32, u32)>,
    /// Bits of a state (unprimed BDD variables).
    pub levels: usize,
    /// BDD variables before the state's, one per candidate modification (the joint
    /// fixpoint over every design; 0 for a search from one initial state).
    pub design_vars: usize,
    /// Variables from this index on are not the task's state variables but static atoms
    /// the joint fixpoint carries (never changed by an action, never decoded into a state).
    pub real_vars: usize,
}

/// Swap attempts of the order's local search, per restart.
const SWAPS: usize = 20_000;

impl Layout {
    /// `groups`: disjoint sets of state variables, each holding at most one true atom in
    /// every reachable state; the other variables of `num_vars` stay binary. `actions`: for
    /// each action, the state variables it reads and those it writes (the causal graph's
    /// edges come from these).
    pub fn new(
        num_vars: usize,
        groups: &[Vec<u32>],
        actions: &[(Vec<u32>, Vec<u32>)],
        design_vars: usize,
    ) -> Layout {
        let mut place = vec![(u32::MAX, 0); num_vars];
        let mut fd: Vec<Vec<u32>> = Vec::new();
        for g in groups.iter().filter(|g| g.len() >= 2) {
            let mut g = g.clone();
            g.sort_unstable();
            for (k, &v) in g.iter().enumerate() {
                place[v as usize] = (fd.len() as u32, k as u32 + 1);
            }
            fd.push(g);
        }
        for (v, p) in place.iter_mut().enumerate() {
            if p.0 == u32::MAX {
                *p = (fd.len() as u32, 1);
                fd.push(vec![v as u32]);
            }
        }
        let order = causal_order(fd.len(), &place, actions);
        let mut level = 0;
        let mut levels = vec![Vec::new(); fd.len()];
        for &f in &order {
            let width = (usize::BITS - fd[f].len().leading_zeros()) as usize;
            levels[f] = (level..level + width).collect();
            level += width;
        }
        // At least two BDD variables, so that a task without state variables still has a
        // well-formed variable set.
        let vars = BddVariableSet::new_anonymous((design_vars + 2 * level).max(2) as u16);
        let fd = fd
            .into_iter()
            .zip(levels)
            .map(|(atoms, levels)| FdVar { atoms, levels })
            .collect();
        Layout {
            vars,
            fd,
            place,
            levels: level,
            design_vars,
            real_vars: num_vars,
        }
    }

    /// Whether the BDD library's 16-bit variable ids hold this many state bits, primed too,
    /// after this many design variables.
    pub fn fits(levels: usize, design_vars: usize) -> bool {
        design_vars + 2 * levels < u16::MAX as usize
    }

    pub fn unprimed(&self, level: usize) -> BddVariable {
        BddVariable::from_index(self.design_vars + 2 * level)
    }

    pub fn primed(&self, level: usize) -> BddVariable {
        BddVariable::from_index(self.design_vars + 2 * level + 1)
    }

    /// The variable of candidate modification `m`.
    pub fn design(&self, m: usize) -> BddVariable {
        BddVariable::from_index(m)
    }

    /// Whether BDD variable `v` is a primed state bit.
    pub fn is_primed(&self, v: BddVariable) -> bool {
        let i = v.to_index();
        i >= self.design_vars && (i - self.design_vars) % 2 == 1
    }

    /// The literals fixing finite-domain variable `f` to `value`, unprimed or primed.
    pub fn value(&self, f: usize, value: u32, primed: bool) -> Vec<(BddVariable, bool)> {
        self.fd[f]
            .levels
            .iter()
            .enumerate()
            .map(|(j, &l)| {
                let v = if primed {
                    self.primed(l)
                } else {
                    self.unprimed(l)
                };
                (v, value >> j & 1 == 1)
            })
            .collect()
    }

    /// The states where state variable `v`'s atom holds (its finite-domain variable has its
    /// value), unprimed.
    pub fn holds(&self, v: usize) -> Bdd {
        let (f, k) = self.place[v];
        self.vars
            .mk_true()
            .select(&self.value(f as usize, k, false))
    }

    /// Whether finite-domain variable `f` is a carried static atom (see `real_vars`).
    pub fn is_frozen(&self, f: usize) -> bool {
        self.fd[f].atoms[0] as usize >= self.real_vars
    }

    /// The value of every finite-domain variable in `state` (one bit per state variable;
    /// carried static atoms read 0).
    pub fn values_of(&self, state: &[u64]) -> Vec<u32> {
        let mut values = vec![0u32; self.fd.len()];
        for v in bits::ones(state) {
            let (f, k) = self.place[v];
            values[f as usize] = k;
        }
        values
    }

    /// The literals of a whole state, unprimed (carried static atoms left free).
    pub fn state(&self, state: &[u64]) -> Vec<(BddVariable, bool)> {
        let values = self.values_of(state);
        (0..self.fd.len())
            .filter(|&f| !self.is_frozen(f))
            .flat_map(|f| self.value(f, values[f], false))
            .collect()
    }

    /// The state (one bit per state variable, `words` words) whose bits, by level, are
    /// `level_bits`. A value past a variable's atoms (no reachable state has one) is "none".
    pub fn decode(&self, level_bits: &[bool], words: usize) -> Vec<u64> {
        let mut out = vec![0u64; words];
        for f in self
            .fd
            .iter()
            .filter(|f| (f.atoms[0] as usize) < self.real_vars)
        {
            let value: usize = f
                .levels
                .iter()
                .enumerate()
                .map(|(j, &l)| usize::from(level_bits[l]) << j)
                .sum();
            if value > 0 && value <= f.atoms.len() {
                bits::set(&mut out, f.atoms[value - 1] as usize);
            }
        }
        out
    }
}

/// An order of the `n` finite-domain variables (a permutation: position → variable) that
/// keeps the causal graph's neighbours close: a local search over swaps from the variables'
/// own order, keeping a swap when it lowers `Σ w(u, v) · (pos u − pos v)²`.
fn causal_order(n: usize, place: &[(u32, u32)], actions: &[(Vec<u32>, Vec<u32>)]) -> Vec<usize> {
    let mut weight: hashbrown::HashMap<(u32, u32), u64> = hashbrown::HashMap::new();
    let fd_of = |vs: &[u32]| -> Vec<u32> {
        let mut f: Vec<u32> = vs.iter().map(|&v| place[v as usize].0).collect();
        f.sort_unstable();
        f.dedup();
        f
    };
    let mut edges_of = Vec::new();
    for (read, written) in actions {
        let (r, w) = (fd_of(read), fd_of(written));
        for &e in &w {
            for &u in r.iter().chain(&w) {
                if u < e {
                    edges_of.push((u, e));
                }
            }
        }
    }
    for e in edges_of {
        *weight.entry(e).or_insert(0) += 1;
    }
    let mut adj: Vec<Vec<(usize, u64)>> = vec![Vec::new(); n];
    for (&(u, v), &w) in &weight {
        adj[u as usize].push((v as usize, w));
        adj[v as usize].push((u as usize, w));
    }
    let mut pos: Vec<i64> = (0..n as i64).collect();
    if n < 3 || adj.iter().all(Vec::is_empty) {
        return (0..n).collect();
    }
    // The cost's change when variables `a` and `b` trade places.
    let delta = |pos: &[i64], a: usize, b: usize| -> i64 {
        let (pa, pb) = (pos[a], pos[b]);
        let mut d = 0i64;
        for &(u, w) in &adj[a] {
            if u != b {
                let pu = pos[u];
                d += w as i64 * ((pb - pu).pow(2) - (pa - pu).pow(2));
            }
        }
        for &(u, w) in &adj[b] {
            if u != a {
                let pu = pos[u];
                d += w as i64 * ((pa - pu).pow(2) - (pb - pu).pow(2));
            }
        }
        d
    };
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for _ in 0..SWAPS.max(n * 8) {
        let a = (next() % n as u64) as usize;
        let b = (next() % n as u64) as usize;
        if a != b && delta(&pos, a, b) < 0 {
            pos.swap(a, b);
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&f| pos[f]);
    order
}
