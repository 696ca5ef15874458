//! The design problem on the diagrams (SPEC §3, §8): which designs qualify, as a BDD over the
//! candidates' variables, and the cheapest of them by a shortest path through it.
//!
//! Both models' final states under every design, `RG^H(ξ, s)` and `RG^R(ξ, s)`, are BDDs over
//! one layout with the design variables first ([`super::joint`]). A recursion over pairs of
//! their nodes walks the design variables together; where both are fixed, the two nodes
//! reached are the two final-state sets of those designs, and a second recursion over pairs of
//! nodes computes their MnGD and MxGD directly on the diagrams, finite-domain variable by
//! finite-domain variable: two values of one variable differ on no atom if equal, else on one
//! atom per value that is not "none" (SPEC §8). Both recursions are memoised on node pairs, so
//! designs that lead to the same pair of sets share one computation.

use super::joint::JointPair;
use super::layout::Layout;
use crate::ground::Side;
use crate::pair::{Design, Limit};
use biodivine_lib_bdd::{Bdd, BddPointer};
use hashbrown::HashMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The designs that qualify, and those after which both models have a plan, as BDDs over the
/// design variables.
pub struct DesignDiagram {
    layout: Arc<Layout>,
    /// Both models' final states under every design.
    human: Bdd,
    robot: Bdd,
    pub qualifying: Bdd,
    pub solvable: Bdd,
    /// Pairs of final-state sets whose bounds were computed (one per distinct pair, however
    /// many designs lead to it).
    pub set_pairs: usize,
}

/// The two extremes of the divergence between two state sets, computed on their diagrams.
struct Distances<'a> {
    layout: &'a Layout,
    h: &'a Bdd,
    r: &'a Bdd,
    /// Finite-domain variables in the diagrams' order.
    order: Vec<usize>,
    memo: HashMap<(u32, u32, u32), Option<(u32, u32)>>,
}

impl<'a> Distances<'a> {
    fn new(layout: &'a Layout, h: &'a Bdd, r: &'a Bdd) -> Self {
        let mut order: Vec<usize> = (0..layout.fd.len()).collect();
        order.sort_by_key(|&f| layout.fd[f].levels.first().copied().unwrap_or(0));
        Distances {
            layout,
            h,
            r,
            order,
            memo: HashMap::new(),
        }
    }

    /// The values finite-domain variable `f` takes below `node` of `bdd`, each with the node
    /// its bits lead to.
    fn values(&self, bdd: &Bdd, node: BddPointer, f: usize) -> Vec<(u32, BddPointer)> {
        let levels = &self.layout.fd[f].levels;
        let mut out = Vec::new();
        let mut stack = vec![(0usize, 0u32, node)];
        while let Some((j, value, n)) = stack.pop() {
            if n.is_zero() {
                continue;
            }
            if j == levels.len() {
                out.push((value, n));
                continue;
            }
            let var = self.layout.unprimed(levels[j]);
            if !n.is_terminal() && bdd.var_of(n) == var {
                stack.push((j + 1, value, bdd.low_link_of(n)));
                stack.push((j + 1, value | 1 << j, bdd.high_link_of(n)));
            } else {
                stack.push((j + 1, value, n));
                stack.push((j + 1, value | 1 << j, n));
            }
        }
        out
    }

    /// (MnGD, MxGD) between the sets below `h` and `r` from position `p` of the order on;
    /// `None` if either is empty.
    fn extremes(&mut self, h: BddPointer, r: BddPointer, p: usize) -> Option<(u32, u32)> {
        if h.is_zero() || r.is_zero() {
            return None;
        }
        if p == self.order.len() {
            return Some((0, 0));
        }
        let key = (h.to_index() as u32, r.to_index() as u32, p as u32);
        if let Some(&v) = self.memo.get(&key) {
            return v;
        }
        let f = self.order[p];
        let (vh, vr) = (self.values(self.h, h, f), self.values(self.r, r, f));
        let mut best: Option<(u32, u32)> = None;
        for &(a, ch) in &vh {
            for &(b, cr) in &vr {
                let Some((lo, hi)) = self.extremes(ch, cr, p + 1) else {
                    continue;
                };
                let d = if a == b {
                    0
                } else {
                    u32::from(a != 0) + u32::from(b != 0)
                };
                best = Some(match best {
                    None => (lo + d, hi + d),
                    Some((l, u)) => (l.min(lo + d), u.max(hi + d)),
                });
            }
        }
        self.memo.insert(key, best);
        best
    }
}

impl DesignDiagram {
    /// The designs within `(max_lower, max_upper)` from both models' joint fixpoints;
    /// `None` once `cancel` is set.
    pub fn build(
        joint: &JointPair,
        max_lower: Limit,
        max_upper: Limit,
        cancel: Option<&AtomicBool>,
    ) -> Option<DesignDiagram> {
        let h = &joint[Side::Human.index()].goal_states;
        let r = &joint[Side::Robot.index()].goal_states;
        let layout = joint[Side::Human.index()].layout.clone();
        let mut dist = Distances::new(&layout, h, r);
        let accept =
            |(lo, hi): (u32, u32)| max_lower.allows(lo as usize) && max_upper.allows(hi as usize);
        let mut walk = DesignWalk::new(&layout, h, r, &mut dist, &accept, cancel);
        let (qualifying, solvable) = walk.pair(h.root_pointer(), r.root_pointer(), 0)?;
        let set_pairs = walk.leaves;
        Some(DesignDiagram {
            layout: layout.clone(),
            human: h.clone(),
            robot: r.clone(),
            qualifying,
            solvable,
            set_pairs,
        })
    }

    /// (MnGD, MxGD) after design `d`, on its cofactors of the two diagrams; `None` if a
    /// model has no plan.
    pub fn bounds(&self, d: &Design) -> Option<(u32, u32)> {
        let cube: Vec<_> = (0..self.layout.design_vars)
            .map(|i| (self.layout.design(i), d.ids().contains(&(i as u32))))
            .collect();
        let (h, r) = (self.human.restrict(&cube), self.robot.restrict(&cube));
        Distances::new(&self.layout, &h, &r).extremes(h.root_pointer(), r.root_pointer(), 0)
    }

    /// The cheapest qualifying designs: their cost and every design of that cost (sorted
    /// indices), or `None` if none qualifies; `Err(n)` once more than `max` are listed.
    pub fn cheapest(&self, costs: &[u64], max: usize) -> Result<Option<(u64, Vec<Design>)>, usize> {
        let q = &self.qualifying;
        if q.is_false() {
            return Ok(None);
        }
        let m = self.layout.design_vars;
        let var_index = |n: BddPointer| -> usize {
            if n.is_terminal() {
                m
            } else {
                q.var_of(n).to_index()
            }
        };
        // Cheapest completion below each node (variables a node skips are left out: free).
        fn fill(
            q: &Bdd,
            n: BddPointer,
            costs: &[u64],
            best: &mut HashMap<u32, Option<u64>>,
        ) -> Option<u64> {
            if n.is_zero() {
                return None;
            }
            if n.is_one() {
                return Some(0);
            }
            if let Some(&b) = best.get(&(n.to_index() as u32)) {
                return b;
            }
            let v = q.var_of(n).to_index();
            let lo = fill(q, q.low_link_of(n), costs, best);
            let hi = fill(q, q.high_link_of(n), costs, best).map(|c| c + costs[v]);
            let b = match (lo, hi) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
            best.insert(n.to_index() as u32, b);
            b
        }
        let mut best: HashMap<u32, Option<u64>> = HashMap::new();
        let cost_below = |n: BddPointer, best: &HashMap<u32, Option<u64>>| -> Option<u64> {
            if n.is_zero() {
                None
            } else if n.is_one() {
                Some(0)
            } else {
                best.get(&(n.to_index() as u32)).copied().flatten()
            }
        };
        fill(q, q.root_pointer(), costs, &mut best);
        let Some(min) = cost_below(q.root_pointer(), &best) else {
            return Ok(None);
        };
        // Every path of exactly the minimum cost; a skipped variable may be chosen only if
        // it costs nothing.
        let mut out = Vec::new();
        let mut stack: Vec<(BddPointer, usize, u64, Vec<u32>)> =
            vec![(q.root_pointer(), 0, min, Vec::new())];
        while let Some((n, i, left, chosen)) = stack.pop() {
            if i == m {
                if n.is_one() && left == 0 {
                    out.push(Design::new(chosen));
                    if out.len() > max {
                        return Err(max);
                    }
                }
                continue;
            }
            if var_index(n) == i {
                for (child, take) in [(q.low_link_of(n), false), (q.high_link_of(n), true)] {
                    let c = if take { costs[i] } else { 0 };
                    if cost_below(child, &best).is_some_and(|b| b + c == left) {
                        let mut next = chosen.clone();
                        if take {
                            next.push(i as u32);
                        }
                        stack.push((child, i + 1, left - c, next));
                    }
                }
            } else {
                stack.push((n, i + 1, left, chosen.clone()));
                if costs[i] == 0 {
                    let mut next = chosen;
                    next.push(i as u32);
                    stack.push((n, i + 1, left, next));
                }
            }
        }
        Ok(Some((min, out)))
    }
}

/// The recursion over the design variables of both final-state diagrams.
struct DesignWalk<'a, 'd> {
    layout: &'a Layout,
    h: &'a Bdd,
    r: &'a Bdd,
    dist: &'d mut Distances<'a>,
    memo: HashMap<(u32, u32, u32), (Bdd, Bdd)>,
    /// Which bounds (MnGD, MxGD) make a design count.
    accept: &'d dyn Fn((u32, u32)) -> bool,
    leaves: usize,
    /// Every (MnGD, MxGD) some design has.
    seen: std::collections::BTreeSet<(u32, u32)>,
    cancel: Option<&'a AtomicBool>,
}

impl<'a, 'd> DesignWalk<'a, 'd> {
    fn new(
        layout: &'a Layout,
        h: &'a Bdd,
        r: &'a Bdd,
        dist: &'d mut Distances<'a>,
        accept: &'d dyn Fn((u32, u32)) -> bool,
        cancel: Option<&'a AtomicBool>,
    ) -> Self {
        DesignWalk {
            layout,
            h,
            r,
            dist,
            memo: HashMap::new(),
            accept,
            leaves: 0,
            seen: Default::default(),
            cancel,
        }
    }

    /// (qualifying, solvable) over design variables `i..` below `h` and `r`; `None` once
    /// cancelled.
    fn pair(&mut self, h: BddPointer, r: BddPointer, i: usize) -> Option<(Bdd, Bdd)> {
        let vars = &self.layout.vars;
        if h.is_zero() || r.is_zero() {
            return Some((vars.mk_false(), vars.mk_false()));
        }
        let key = (h.to_index() as u32, r.to_index() as u32, i as u32);
        if let Some(v) = self.memo.get(&key) {
            return Some(v.clone());
        }
        if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return None;
        }
        let out = if i == self.layout.design_vars {
            self.leaves += 1;
            let e = self.dist.extremes(h, r, 0);
            self.seen.extend(e);
            let ok = e.is_some_and(self.accept);
            (
                if ok { vars.mk_true() } else { vars.mk_false() },
                vars.mk_true(),
            )
        } else {
            let x = self.layout.design(i);
            let split = |b: &Bdd, n: BddPointer| {
                if !n.is_terminal() && b.var_of(n) == x {
                    (b.low_link_of(n), b.high_link_of(n))
                } else {
                    (n, n)
                }
            };
            let ((h0, h1), (r0, r1)) = (split(self.h, h), split(self.r, r));
            let (q0, s0) = self.pair(h0, r0, i + 1)?;
            let (q1, s1) = self.pair(h1, r1, i + 1)?;
            let v = vars.mk_var(x);
            (
                Bdd::if_then_else(&v, &q1, &q0),
                Bdd::if_then_else(&v, &s1, &s0),
            )
        };
        self.memo.insert(key, out.clone());
        Some(out)
    }
}

/// One point of the frontier from the diagrams: its cost, bounds and every design with them.
pub type RawPoint = (u64, u32, u32, Vec<Design>);

/// [`frontier`]'s answer.
pub struct DiagramFrontier {
    pub points: Vec<RawPoint>,
    /// Whether some design gives both models a plan.
    pub solvable: bool,
    /// Pairs of final-state sets whose bounds were computed.
    pub set_pairs: usize,
}

/// The design frontier (SPEC §7) on the diagrams: for each (MnGD, MxGD) some design has, the
/// cheapest designs with exactly those bounds (a costlier one is dominated by them), then the
/// points no other dominates. Returns the points, whether some design gives both models a
/// plan, and the pairs of final-state sets whose bounds were computed; `None` once
/// cancelled; `Err(n)` once a point has more than `max` designs.
pub fn frontier(
    joint: &JointPair,
    costs: &[u64],
    max: usize,
    cancel: Option<&AtomicBool>,
) -> Option<Result<DiagramFrontier, usize>> {
    let h = &joint[Side::Human.index()].goal_states;
    let r = &joint[Side::Robot.index()].goal_states;
    let layout = joint[Side::Human.index()].layout.clone();
    let mut dist = Distances::new(&layout, h, r);
    let all = |_: (u32, u32)| true;
    let (seen, solvable, set_pairs) = {
        let mut walk = DesignWalk::new(&layout, h, r, &mut dist, &all, cancel);
        let (_, solvable) = walk.pair(h.root_pointer(), r.root_pointer(), 0)?;
        (walk.seen.clone(), !solvable.is_false(), walk.leaves)
    };
    let mut points: Vec<RawPoint> = Vec::new();
    for v in seen {
        let exactly = move |e: (u32, u32)| e == v;
        let mut walk = DesignWalk::new(&layout, h, r, &mut dist, &exactly, cancel);
        let (q, _) = walk.pair(h.root_pointer(), r.root_pointer(), 0)?;
        let diagram = DesignDiagram {
            layout: layout.clone(),
            human: h.clone(),
            robot: r.clone(),
            qualifying: q,
            solvable: layout.vars.mk_false(),
            set_pairs: 0,
        };
        match diagram.cheapest(costs, max) {
            Ok(Some((cost, designs))) => points.push((cost, v.0, v.1, designs)),
            Ok(None) => {}
            Err(n) => return Some(Err(n)),
        }
    }
    let key = |p: &RawPoint| (p.0, p.1 as usize, p.2 as usize);
    let undominated: Vec<RawPoint> = points
        .iter()
        .filter(|p| {
            !points
                .iter()
                .any(|o| crate::design::frontier::dominates(key(o), key(p)))
        })
        .cloned()
        .collect();
    let mut out = undominated;
    out.sort_by_key(|p| (p.0, p.1, p.2));
    Some(Ok(DiagramFrontier {
        points: out,
        solvable,
        set_pairs,
    }))
}
