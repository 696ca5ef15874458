//! Bindings of one precondition disjunct against the facts reached so far.
//!
//! Both the join over the positive atoms and the enumeration of the variables no atom binds
//! are iterative: a precondition with 100,000 atoms or an action with 100,000 parameters is
//! wide input, not deep input, and must not cost a stack frame per atom or variable.

use super::formula::{LAtom, LTerm};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};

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
pub(super) fn enumerate(
    v: &Variant,
    facts: &Facts,
    nobjects: usize,
    out: &mut dyn FnMut(&[Option<u32>]) -> bool,
) {
    let allowed: Vec<Vec<bool>> = v
        .var_objects
        .iter()
        .map(|objs| {
            let mut m = vec![false; nobjects];
            for &o in objs {
                m[o as usize] = true;
            }
            m
        })
        .collect();
    let order = join_order(v, facts);
    let lists: Vec<&[Vec<u32>]> = order
        .iter()
        .map(|&i| {
            facts
                .get(&v.pos[i].predicate)
                .map_or(&[][..], Vec::as_slice)
        })
        .collect();
    if lists.iter().any(|l| l.is_empty()) {
        return;
    }
    let atoms: Vec<&LAtom> = order.iter().map(|&i| &v.pos[i]).collect();
    let mut binding = vec![None; v.var_objects.len()];
    join(v, &atoms, &lists, &allowed, &mut binding, out);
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

/// Backtracking join with an explicit stack: level `k` tries the facts of `atoms[k]` from
/// `next[k]` on and remembers in `newly[k]` the variables its current fact bound.
fn join(
    v: &Variant,
    atoms: &[&LAtom],
    lists: &[&[Vec<u32>]],
    allowed: &[Vec<bool>],
    b: &mut [Option<u32>],
    out: &mut dyn FnMut(&[Option<u32>]) -> bool,
) {
    let n = atoms.len();
    let mut next = vec![0usize; n];
    let mut newly: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut k = 0;
    loop {
        if k == n {
            if !free_vars(v, b, out) || n == 0 {
                return;
            }
            k -= 1;
            continue;
        }
        for i in newly[k].drain(..) {
            b[i] = None;
        }
        let mut matched = false;
        while next[k] < lists[k].len() {
            let fact = &lists[k][next[k]];
            next[k] += 1;
            if try_fact(atoms[k], fact, allowed, b, &mut newly[k]) {
                matched = true;
                break;
            }
        }
        if matched {
            k += 1;
            if k < n {
                next[k] = 0;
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
