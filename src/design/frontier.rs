//! The design frontier (SPEC §7): every design's point `(cost, MnGD, MxGD)`, reduced to the
//! points no other qualifying design dominates, each with every design that has it.
//!
//! The walk is the design search's cost-ordered one ([`CostOrder`]), over every subset of the
//! candidates, with the same [`Ticker`] for the designs limit, memory and cancellation. Each
//! design's bounds come from the two final-state sets (the engine caches them by initial
//! state, so designs that give a model the same initial state share one search).
//!
//! Because designs come in order of cost, a new point can only dominate points of its own
//! cost: every point kept so far is at most as costly. So the frontier is kept as it goes,
//! and a design dominated on arrival is dropped at once instead of being stored.
//!
//! Two prunings, both exact:
//! - no design has MnGD or MxGD below 0, so once a point `(c, 0, 0)` is on the frontier every
//!   design costing more than `c` is dominated by it (as low, as high, cheaper), and the walk
//!   stops after the designs of cost `c`;
//! - MxGD ≥ MnGD, so a design whose MnGD alone shows it dominated (a kept point is at most as
//!   costly, has both bounds at most this MnGD, and is cheaper or lower) needs no MxGD.

use super::order::CostOrder;
use super::{Progress, SearchConfig, SearchError, Ticker};
use crate::engine::Engine;
use crate::engine::divergence::{max_divergence, min_divergence};
use crate::engine::reach::vec_growth;
use crate::limits::MemoryLimit;
use crate::pair::{Design, Limit};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// The frontier walk's limits: the same as the design search's.
#[derive(Clone, Debug)]
pub struct FrontierConfig {
    /// Stop with a cancellation error once this is set.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Give up (as a resource limit) after checking this many designs.
    pub max_designs: usize,
    /// Cap on the process's live heap for the walk's own structures.
    pub memory: MemoryLimit,
}

impl Default for FrontierConfig {
    fn default() -> Self {
        FrontierConfig {
            cancel: None,
            max_designs: super::DEFAULT_MAX_DESIGNS,
            memory: MemoryLimit::process_default(),
        }
    }
}

/// One point of the frontier and every design that has exactly it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Point {
    pub cost: u64,
    pub lower: usize,
    pub upper: usize,
    /// Sorted by their modifications' names (`Pair::design_names`).
    pub designs: Vec<Design>,
}

/// The frontier of a design problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frontier {
    /// By cost, then MnGD, then MxGD.
    pub points: Vec<Point>,
    /// Whether some design gives both models a plan; when not, `points` is empty and no
    /// subset of the candidates makes both solvable.
    pub solvable: bool,
    pub designs_checked: usize,
    /// Designs dropped without computing their MxGD (see [`dominated_whatever_upper`]).
    pub skipped_upper: usize,
    /// Whether the walk stopped early at a `(c, 0, 0)` point (see the module doc).
    pub pruned: bool,
    pub elapsed: Duration,
}

/// Whether `a` dominates `b` (SPEC §7): at most as costly, as low and as high, and better
/// in one of the three.
pub fn dominates(a: (u64, usize, usize), b: (u64, usize, usize)) -> bool {
    a.0 <= b.0 && a.1 <= b.1 && a.2 <= b.2 && a != b
}

/// Compute the frontier over every subset of `engine.pair().modifications`.
pub fn frontier(
    engine: &dyn Engine,
    cfg: &FrontierConfig,
    progress: &mut dyn FnMut(&Progress),
) -> Result<Frontier, SearchError> {
    // The ticker reads its limits from a search configuration; the bounds limits are unused.
    let search_cfg = SearchConfig {
        max_lower: Limit::Any,
        max_upper: Limit::Any,
        all: true,
        cancel: cfg.cancel.clone(),
        max_designs: cfg.max_designs,
        memory: cfg.memory,
        ..SearchConfig::default()
    };
    let mut t = Ticker {
        start: Instant::now(),
        checked: 0,
        budget: 0,
        cfg: &search_cfg,
        progress,
    };
    let pair = engine.pair();
    let fluents = pair.grounding.table.num_visible() as u32;
    let mut order = CostOrder::new(pair.modifications.iter().map(|m| m.cost).collect());
    let mut points: Vec<Point> = Vec::new();
    let mut solvable = false;
    let mut pruned = false;
    let mut skipped_upper = 0;
    // The cost of a `(c, 0, 0)` point, once one is found.
    let mut zero_at: Option<u64> = None;
    while let Some((d, cost)) = order.next() {
        if zero_at.is_some_and(|c| cost > c) {
            pruned = true;
            break;
        }
        // The next design may add a point, or join the largest point's list of designs.
        let joins = points
            .iter()
            .map(|p| vec_growth(&p.designs, 1))
            .max()
            .unwrap_or(0);
        let ids = pair.modifications.len() * std::mem::size_of::<u32>();
        let growth = order.growth_bytes() + vec_growth(&points, 1).max(joins) + ids;
        t.tick(cost, growth)?;
        let (h, r) = engine.final_states_both(&d)?;
        let Some(lo) = min_divergence(&h.set, &r.set) else {
            continue; // a model has no plan: the design does not qualify
        };
        solvable = true;
        let lower = lo.2 as usize;
        if dominated_whatever_upper(&points, cost, lower) {
            skipped_upper += 1;
            continue;
        }
        let Some(hi) = max_divergence(&h.set, &r.set, fluents) else {
            continue; // unreachable: both sets are non-empty
        };
        let upper = hi.2 as usize;
        if lower == 0 && upper == 0 {
            zero_at = Some(cost);
        }
        insert(&mut points, cost, lower, upper, d);
    }
    for p in &mut points {
        p.designs.sort_by_cached_key(|d| pair.design_names(d));
    }
    points.sort_by_key(|p| (p.cost, p.lower, p.upper));
    Ok(Frontier {
        points,
        solvable,
        designs_checked: t.checked,
        skipped_upper,
        pruned,
        elapsed: t.start.elapsed(),
    })
}

/// Whether a design of this cost and MnGD is dominated whatever its MxGD: MxGD ≥ MnGD (the
/// largest difference over pairs of final states is at least the smallest), so a point at
/// most as costly, with MnGD and MxGD at most `lower`, and cheaper or lower, dominates
/// `(cost, lower, u)` for every `u ≥ lower`. (A point equal in cost and MnGD is not enough:
/// the design may have exactly its point, and then it joins it.)
fn dominated_whatever_upper(points: &[Point], cost: u64, lower: usize) -> bool {
    points.iter().any(|p| {
        p.cost <= cost && p.lower <= lower && p.upper <= lower && (p.cost < cost || p.lower < lower)
    })
}

/// Add a design's point to a frontier whose points all cost at most `cost`.
fn insert(points: &mut Vec<Point>, cost: u64, lower: usize, upper: usize, d: Design) {
    let new = (cost, lower, upper);
    if let Some(p) = points
        .iter_mut()
        .find(|p| (p.cost, p.lower, p.upper) == new)
    {
        p.designs.push(d);
        return;
    }
    if points
        .iter()
        .any(|p| dominates((p.cost, p.lower, p.upper), new))
    {
        return;
    }
    // Only a point of the same cost can be dominated by the new one (the others are cheaper).
    points.retain(|p| !dominates(new, (p.cost, p.lower, p.upper)));
    points.push(Point {
        cost,
        lower,
        upper,
        designs: vec![d],
    });
}

impl Frontier {
    /// The cheapest point with MnGD ≤ `l` and MxGD ≤ `k`: its cost is the `(l, k)` query's
    /// cheapest cost, and its designs are among that query's cheapest designs (SPEC §7).
    pub fn cheapest_within(&self, l: Limit, k: Limit) -> Option<&Point> {
        self.points
            .iter()
            .find(|p| l.allows(p.lower) && k.allows(p.upper))
    }

    /// The corners of a step line: at each cost `x` from the cheapest point's to `end`, the
    /// least `value` (MnGD or MxGD) of a frontier point costing at most `x`. It only falls, at
    /// the costs where a point improves on every cheaper one.
    pub fn steps(&self, value: impl Fn(&Point) -> usize, end: u64) -> Vec<(u64, usize)> {
        let mut out: Vec<(u64, usize)> = Vec::new();
        let mut best: Option<usize> = None;
        for p in &self.points {
            let v = value(p);
            if best.is_some_and(|b| v >= b) {
                continue;
            }
            if let Some(b) = best
                && out.last() != Some(&(p.cost, b))
            {
                out.push((p.cost, b));
            }
            out.push((p.cost, v));
            best = Some(v);
        }
        if let (Some(b), Some(&(last, _))) = (best, out.last())
            && end > last
        {
            out.push((end, b));
        }
        out
    }
}

/// The frontier computed on the diagrams of the symbolic fixpoint over every design, not by
/// walking designs ([`crate::engine::symbolic::designs::frontier`]): the same points, for
/// STRIPS pairs. `designs_checked` counts the pairs of final-state sets whose bounds were
/// computed.
pub fn on_diagram(engine: &dyn Engine, cfg: &FrontierConfig) -> Result<Frontier, SearchError> {
    let start = Instant::now();
    let pair = engine.pair();
    let f = engine
        .frontier_diagram(cfg.max_designs)?
        .map_err(|why| SearchError::Compile(format!("the frontier on the diagrams: {why}")))?
        .map_err(|n| {
            SearchError::Limit(crate::limits::LimitHit {
                resource: "designs",
                reached: format!(
                    "more than {} designs at one point of the frontier",
                    crate::limits::thousands(n as u64)
                ),
                flag: format!("--max-designs {n}"),
            })
        })?;
    let points = f
        .points
        .into_iter()
        .map(|(cost, lower, upper, mut designs)| {
            designs.sort_by_key(|d| pair.design_names(d));
            Point {
                cost,
                lower: lower as usize,
                upper: upper as usize,
                designs,
            }
        })
        .collect();
    Ok(Frontier {
        points,
        solvable: f.solvable,
        designs_checked: f.set_pairs,
        skipped_upper: 0,
        pruned: false,
        elapsed: start.elapsed(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn insert_keeps_only_undominated_points() {
        let mut pts = Vec::new();
        insert(&mut pts, 0, 3, 5, Design::new(vec![]));
        insert(&mut pts, 1, 3, 6, Design::new(vec![0])); // dominated by (0,3,5)
        insert(&mut pts, 1, 2, 6, Design::new(vec![1]));
        insert(&mut pts, 1, 2, 4, Design::new(vec![2])); // dominates (1,2,6)
        insert(&mut pts, 1, 2, 4, Design::new(vec![3])); // tie
        let got: Vec<_> = pts
            .iter()
            .map(|p| (p.cost, p.lower, p.upper, p.designs.len()))
            .collect();
        assert_eq!(got, vec![(0, 3, 5, 1), (1, 2, 4, 2)]);
    }

    #[test]
    fn steps_fall_only_where_a_point_improves() {
        let p = |cost, lower, upper| Point {
            cost,
            lower,
            upper,
            designs: vec![],
        };
        let f = Frontier {
            points: vec![p(0, 1, 5), p(1, 0, 3), p(1, 1, 1), p(2, 0, 0)],
            solvable: true,
            designs_checked: 0,
            skipped_upper: 0,
            pruned: false,
            elapsed: Duration::ZERO,
        };
        assert_eq!(
            f.steps(|p| p.lower, 3),
            vec![(0, 1), (1, 1), (1, 0), (3, 0)]
        );
        assert_eq!(
            f.steps(|p| p.upper, 3),
            vec![(0, 5), (1, 5), (1, 3), (1, 1), (2, 1), (2, 0), (3, 0)]
        );
    }

    #[test]
    fn a_low_enough_point_dominates_whatever_the_upper() {
        let pts = vec![Point {
            cost: 1,
            lower: 1,
            upper: 2,
            designs: vec![],
        }];
        // Cheaper, and both bounds ≤ 2 ≤ any MxGD of a design with MnGD 2.
        assert!(dominated_whatever_upper(&pts, 2, 2));
        // Same cost, lower MnGD.
        assert!(dominated_whatever_upper(&pts, 1, 2));
        // MnGD 1 < the point's MxGD 2: a design with MxGD 1 would not be dominated.
        assert!(!dominated_whatever_upper(&pts, 2, 1));
        // Cheaper than the point.
        assert!(!dominated_whatever_upper(&pts, 0, 5));
        // Same cost and MnGD as a (1, 2, 2) point: the design may have exactly that point.
        let tie = vec![Point {
            cost: 1,
            lower: 2,
            upper: 2,
            designs: vec![],
        }];
        assert!(!dominated_whatever_upper(&tie, 1, 2));
    }

    #[test]
    fn dominance_needs_a_strict_improvement() {
        assert!(!dominates((1, 1, 1), (1, 1, 1)));
        assert!(dominates((0, 1, 1), (1, 1, 1)));
        assert!(!dominates((0, 2, 1), (1, 1, 1)));
    }
}
