//! Bindings of one precondition disjunct against the facts reached so far.
//!
//! Both the join over the positive atoms and the enumeration of the variables no atom binds
//! are iterative: a precondition with 100,000 atoms or an action with 100,000 parameters is
//! wide input, not deep input, and must not cost a stack frame per atom or variable.

use super::formula::{LAtom, LTerm};
use hashbrown::{HashMap, HashSet};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// One disjunct of a lifted precondition, ready to be joined against reachable facts.
pub(super) struct Variant {
    pub var_objects: Vec<Vec<u32>>,
    /// Variables that must be bound (the named parameters and existential variables used).
    pub needed: Vec<usize>,
    pub pos: Vec<LAtom>,
    pub neg: Vec<LAtom>,
    pub eqs: Vec<(LTerm, LTerm, bool)>,
}

/// Reached facts: predicate id to the argument lists reached for it.
pub(super) type Facts = HashMap<u32, Vec<Vec<u32>>>;

pub(super) fn bind(t: LTerm, b: &[Option<u32>]) -> Option<u32> {
    match t {
        LTerm::Obj(o) => Some(o),
        LTerm::Var(i) => b[i],
    }
}

/// Call `out` with every binding of the variant's variables that satisfies its positive atoms
/// in `facts`, its equalities and the variables' types, until `out` returns `false`.
///
/// The bindings come in the order of a nested scan of each atom's fact list (in the join
/// order): each level looks up only the facts that agree with the arguments bound so far, in
/// list order, so the order is that of a plain scan.
pub(super) fn enumerate(
    v: &Variant,
    facts: &mut FactIndex,
    nobjects: usize,
    out: &mut dyn FnMut(&[Option<u32>]) -> bool,
) {
    let allowed = allowed(v, nobjects);
    let order = join_order(v, &facts.lists);
    if order.iter().any(|&i| facts.len(v.pos[i].predicate) == 0) {
        return;
    }
    let levels = plan_levels(v, &order, vec![false; v.var_objects.len()], facts);
    let mut binding = vec![None; v.var_objects.len()];
    join(v, &levels, facts, &allowed, &mut binding, out);
}

/// Per variable, which objects its type allows.
pub(super) fn allowed(v: &Variant, nobjects: usize) -> Vec<Vec<bool>> {
    v.var_objects
        .iter()
        .map(|objs| {
            let mut m = vec![false; nobjects];
            for &o in objs {
                m[o as usize] = true;
            }
            m
        })
        .collect()
}

/// One level of a join: an atom of the variant, and the index that finds its facts from the
/// arguments bound before it.
pub(super) struct Level {
    atom: usize,
    /// `None`: no argument is bound, every fact of the predicate is a candidate.
    pattern: Option<usize>,
    /// The atom's terms at the pattern's positions.
    key: Vec<LTerm>,
}

/// The levels for joining `order` (indices into `v.pos`) when the variables in `bound` are
/// bound before the first level.
fn plan_levels(
    v: &Variant,
    order: &[usize],
    mut bound: Vec<bool>,
    facts: &mut FactIndex,
) -> Vec<Level> {
    let mut levels = Vec::with_capacity(order.len());
    for &i in order {
        let a = &v.pos[i];
        let mut positions = Vec::new();
        let mut key = Vec::new();
        for (j, t) in a.args.iter().enumerate() {
            let is_bound = match *t {
                LTerm::Obj(_) => true,
                LTerm::Var(x) => bound[x],
            };
            if is_bound {
                positions.push(j);
                key.push(*t);
            }
        }
        for t in &a.args {
            if let LTerm::Var(x) = *t {
                bound[x] = true;
            }
        }
        levels.push(Level {
            atom: i,
            pattern: facts.pattern(a.predicate, positions),
            key,
        });
    }
    levels
}

/// A rule of the incremental fixpoint: when a fact of `v.pos[atom]`'s predicate is reached,
/// bind that atom to it and join the variant's other atoms in this order.
pub(super) struct Trigger {
    pub atom: usize,
    pub levels: Vec<Level>,
}

/// One trigger per distinct positive atom of the variant. The other atoms are joined
/// greedily: fewest unbound variables first, then in precondition order.
pub(super) fn triggers(v: &Variant, facts: &mut FactIndex) -> Vec<Trigger> {
    let mut seen = HashSet::new();
    let distinct: Vec<usize> = (0..v.pos.len())
        .filter(|&i| seen.insert(&v.pos[i]))
        .collect();
    let vars = |i: usize| {
        v.pos[i].args.iter().filter_map(|t| match t {
            LTerm::Var(x) => Some(*x),
            LTerm::Obj(_) => None,
        })
    };
    let mut out = Vec::with_capacity(distinct.len());
    for &t in &distinct {
        let mut first = vec![false; v.var_objects.len()];
        for x in vars(t) {
            first[x] = true;
        }
        let mut bound = first.clone();
        let mut rest: Vec<usize> = distinct.iter().copied().filter(|&i| i != t).collect();
        let mut order = Vec::with_capacity(rest.len());
        while !rest.is_empty() {
            let mut best = 0;
            let mut best_score = usize::MAX;
            for (k, &i) in rest.iter().enumerate() {
                let unbound = vars(i).filter(|&x| !bound[x]).count();
                if unbound < best_score {
                    best = k;
                    best_score = unbound;
                }
            }
            let i = rest.remove(best);
            for x in vars(i) {
                bound[x] = true;
            }
            order.push(i);
        }
        out.push(Trigger {
            atom: t,
            levels: plan_levels(v, &order, first, facts),
        });
    }
    out
}

/// Every binding of the variant in which the trigger's atom is `fact`, against `facts`.
pub(super) fn fire(
    v: &Variant,
    t: &Trigger,
    fact: &[u32],
    facts: &FactIndex,
    allowed: &[Vec<bool>],
    out: &mut dyn FnMut(&[Option<u32>]) -> bool,
) {
    let mut binding = vec![None; v.var_objects.len()];
    let mut newly = Vec::new();
    if !try_fact(&v.pos[t.atom], fact, allowed, &mut binding, &mut newly) {
        return;
    }
    join(v, &t.levels, facts, allowed, &mut binding, out);
}

/// Reached facts, each predicate's in the order reached, with indices on the argument
/// positions the joins bind.
#[derive(Default)]
pub(super) struct FactIndex {
    pub lists: Facts,
    ids: HashMap<(u32, Vec<usize>), usize>,
    patterns: Vec<Pattern>,
    by_predicate: HashMap<u32, Vec<usize>>,
}

/// The facts of one predicate by their arguments at `positions`: indices into its list, in
/// list order.
struct Pattern {
    predicate: u32,
    positions: Vec<usize>,
    buckets: HashMap<Vec<u32>, Vec<u32>>,
}

fn key_of(positions: &[usize], args: &[u32]) -> Vec<u32> {
    positions
        .iter()
        .map(|&j| args.get(j).copied().unwrap_or(u32::MAX))
        .collect()
}

impl FactIndex {
    pub fn len(&self, predicate: u32) -> usize {
        self.lists.get(&predicate).map_or(0, Vec::len)
    }

    pub fn push(&mut self, predicate: u32, args: Vec<u32>) {
        let list = self.lists.entry(predicate).or_default();
        let i = list.len() as u32;
        if let Some(ids) = self.by_predicate.get(&predicate) {
            for &id in ids {
                let p = &mut self.patterns[id];
                p.buckets
                    .entry(key_of(&p.positions, &args))
                    .or_default()
                    .push(i);
            }
        }
        list.push(args);
    }

    /// The index on `positions` of the predicate's facts, made on first use; `None` for no
    /// positions (a scan of the whole list).
    fn pattern(&mut self, predicate: u32, positions: Vec<usize>) -> Option<usize> {
        if positions.is_empty() {
            return None;
        }
        let key = (predicate, positions);
        if let Some(&id) = self.ids.get(&key) {
            return Some(id);
        }
        let mut buckets: HashMap<Vec<u32>, Vec<u32>> = HashMap::new();
        for (i, args) in self.lists.get(&predicate).into_iter().flatten().enumerate() {
            buckets
                .entry(key_of(&key.1, args))
                .or_default()
                .push(i as u32);
        }
        let id = self.patterns.len();
        self.patterns.push(Pattern {
            predicate,
            positions: key.1.clone(),
            buckets,
        });
        self.by_predicate.entry(predicate).or_default().push(id);
        self.ids.insert(key, id);
        Some(id)
    }

    fn candidates<'a>(&'a self, v: &Variant, level: &Level, b: &[Option<u32>]) -> Cands<'a> {
        let predicate = v.pos[level.atom].predicate;
        let list = self.lists.get(&predicate).map_or(&[][..], Vec::as_slice);
        let Some(id) = level.pattern else {
            return Cands::All(list);
        };
        let p = &self.patterns[id];
        debug_assert_eq!(p.predicate, predicate);
        let mut key = Vec::with_capacity(level.key.len());
        for &t in &level.key {
            match bind(t, b) {
                Some(o) => key.push(o),
                None => return Cands::All(&[]),
            }
        }
        match p.buckets.get(&key) {
            Some(ix) => Cands::Some(ix, list),
            None => Cands::All(&[]),
        }
    }
}

/// The facts one level tries, in list order.
#[derive(Clone, Copy)]
enum Cands<'a> {
    All(&'a [Vec<u32>]),
    Some(&'a [u32], &'a [Vec<u32>]),
}

impl<'a> Cands<'a> {
    fn len(self) -> usize {
        match self {
            Cands::All(l) => l.len(),
            Cands::Some(ix, _) => ix.len(),
        }
    }
    fn get(self, k: usize) -> &'a [u32] {
        match self {
            Cands::All(l) => &l[k],
            Cands::Some(ix, l) => &l[ix[k] as usize],
        }
    }
}

/// Join order: first the atoms without variables (plain lookups), then greedily the atom with
/// fewest unbound variables, then fewest facts. A repeated atom is joined once.
///
/// The greedy choice uses a heap with lazy updates: binding a variable only lowers the scores
/// of the atoms that mention it, so a precondition of `n` atoms is ordered in `O(n log n)`,
/// not `O(n²)`.
fn join_order(v: &Variant, facts: &Facts) -> Vec<usize> {
    let mut seen = HashSet::new();
    let distinct: Vec<usize> = (0..v.pos.len())
        .filter(|&i| seen.insert(&v.pos[i]))
        .collect();
    let vars_of = |i: usize| {
        v.pos[i].args.iter().filter_map(|t| match t {
            LTerm::Var(x) => Some(*x),
            LTerm::Obj(_) => None,
        })
    };
    let mut order: Vec<usize> = Vec::with_capacity(distinct.len());
    let mut mentions: Vec<Vec<usize>> = vec![Vec::new(); v.var_objects.len()];
    let mut lifted = Vec::new();
    for &i in &distinct {
        if vars_of(i).next().is_none() {
            order.push(i);
        } else {
            for x in vars_of(i) {
                mentions[x].push(i);
            }
            lifted.push(i);
        }
    }
    let mut bound = vec![false; v.var_objects.len()];
    let mut placed = vec![false; v.pos.len()];
    let score = |i: usize, bound: &[bool]| {
        let unbound = vars_of(i).filter(|&x| !bound[x]).count();
        (
            unbound,
            facts.get(&v.pos[i].predicate).map_or(0, Vec::len),
            i,
        )
    };
    let mut heap: BinaryHeap<Reverse<(usize, usize, usize)>> =
        lifted.iter().map(|&i| Reverse(score(i, &bound))).collect();
    while let Some(Reverse(entry)) = heap.pop() {
        let i = entry.2;
        // A stale entry: the atom was placed, or its score dropped and a fresher entry exists.
        if placed[i] || score(i, &bound) != entry {
            continue;
        }
        placed[i] = true;
        order.push(i);
        for x in vars_of(i) {
            if !bound[x] {
                bound[x] = true;
                for &j in &mentions[x] {
                    if !placed[j] {
                        heap.push(Reverse(score(j, &bound)));
                    }
                }
            }
        }
    }
    order
}

/// Backtracking join with an explicit stack: level `k` tries its candidate facts from
/// `next[k]` on and remembers in `newly[k]` the variables its current fact bound.
fn join(
    v: &Variant,
    levels: &[Level],
    facts: &FactIndex,
    allowed: &[Vec<bool>],
    b: &mut [Option<u32>],
    out: &mut dyn FnMut(&[Option<u32>]) -> bool,
) {
    let n = levels.len();
    if n == 0 {
        free_vars(v, b, out);
        return;
    }
    let mut next = vec![0usize; n];
    let mut newly: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut cands: Vec<Cands> = vec![Cands::All(&[]); n];
    cands[0] = facts.candidates(v, &levels[0], b);
    let mut k = 0;
    loop {
        if k == n {
            if !free_vars(v, b, out) {
                return;
            }
            k -= 1;
            continue;
        }
        for i in newly[k].drain(..) {
            b[i] = None;
        }
        let atom = &v.pos[levels[k].atom];
        let mut matched = false;
        while next[k] < cands[k].len() {
            let fact = cands[k].get(next[k]);
            next[k] += 1;
            if try_fact(atom, fact, allowed, b, &mut newly[k]) {
                matched = true;
                break;
            }
        }
        if matched {
            k += 1;
            if k < n {
                next[k] = 0;
                cands[k] = facts.candidates(v, &levels[k], b);
            }
        } else if k == 0 {
            return;
        } else {
            k -= 1;
        }
    }
}

/// Bind the atom's unbound variables to the fact's objects, if the fact fits; on a misfit the
/// binding is left as it was.
fn try_fact(
    atom: &LAtom,
    fact: &[u32],
    allowed: &[Vec<bool>],
    b: &mut [Option<u32>],
    newly: &mut Vec<usize>,
) -> bool {
    for (t, &o) in atom.args.iter().zip(fact) {
        let fits = match *t {
            LTerm::Obj(c) => c == o,
            LTerm::Var(i) => match b[i] {
                Some(x) => x == o,
                None if allowed[i][o as usize] => {
                    b[i] = Some(o);
                    newly.push(i);
                    true
                }
                None => false,
            },
        };
        if !fits {
            for i in newly.drain(..) {
                b[i] = None;
            }
            return false;
        }
    }
    true
}

/// Every value of the needed variables the join left unbound, as an odometer over their
/// objects; each complete binding that meets the equalities goes to `out`. Returns `false`
/// when `out` asked to stop.
fn free_vars(
    v: &Variant,
    b: &mut [Option<u32>],
    out: &mut dyn FnMut(&[Option<u32>]) -> bool,
) -> bool {
    let free: Vec<usize> = v
        .needed
        .iter()
        .copied()
        .filter(|&i| b[i].is_none())
        .collect();
    if free.iter().any(|&x| v.var_objects[x].is_empty()) {
        return true;
    }
    let mut digit = vec![0usize; free.len()];
    let mut go_on = true;
    loop {
        for (j, &x) in free.iter().enumerate() {
            b[x] = Some(v.var_objects[x][digit[j]]);
        }
        let eq_ok = v
            .eqs
            .iter()
            .all(|&(x, y, p)| (bind(x, b) == bind(y, b)) == p);
        if eq_ok && !out(b) {
            go_on = false;
            break;
        }
        // Advance the odometer; done when every digit has wrapped.
        let mut j = free.len();
        let advanced = loop {
            if j == 0 {
                break false;
            }
            j -= 1;
            digit[j] += 1;
            if digit[j] < v.var_objects[free[j]].len() {
                break true;
            }
            digit[j] = 0;
        };
        if !advanced {
            break;
        }
    }
    for &x in &free {
        b[x] = None;
    }
    go_on
}
