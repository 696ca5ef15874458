//! The design phase of `M^λ_U` (SPEC §4.3): design actions and `design_completed`.

use super::{Builder, lits};
use crate::compile::Kind;
use crate::compile::ir::{Action, Block, Lit, When, ident};
use crate::ground::Side;
use std::ops::RangeInclusive;

/// The useful first budget steps of a modification of cost `c > 0` under budget `tau`, when
/// the earlier modifications cost `before` and the later ones `after` in total: `t - 1` steps
/// are spent by earlier ones, and the `tau - (t - 1 + c)` left must fit the later ones.
pub(in crate::compile) fn first_steps(
    tau: u64,
    c: u64,
    before: u64,
    after: u64,
) -> RangeInclusive<u64> {
    let Some(last_free) = tau.checked_sub(c) else {
        return RangeInclusive::new(1, 0);
    };
    let lo = last_free.saturating_sub(after);
    let hi = last_free.min(before);
    RangeInclusive::new(lo + 1, hi + 1)
}

impl Builder<'_> {
    /// One action per modification and first budget step: a modification of cost c takes
    /// the steps t..t+c-1, right after the steps already spent, and modifications are chosen
    /// in index order (not chosen after a later one), so each design has exactly one design
    /// phase; first steps that the earlier modifications cannot reach, or that leave more
    /// budget than the later ones can spend, get no action. A modification of cost 0 has one
    /// action and takes no step. Without a budget (priced) each modification has one action,
    /// at its cost. The action applies the modification's removes; its adds happen in
    /// `design_completed`, after every remove, so adds win over removes (SPEC 3) whatever the
    /// order.
    pub(super) fn design_block(&self) -> Option<(Block, Vec<u32>)> {
        let Kind::Design { budget: limit } = self.job.kind else {
            return None;
        };
        let mods = &self.job.pair.modifications;
        let mut actions = Vec::new();
        let mut ids = Vec::new();
        for (m, md) in mods.iter().enumerate() {
            let f = &self.f;
            let mut base = vec![Lit::pos(f.design_allowed()), Lit::neg(f.chosen(m))];
            base.extend((m + 1..mods.len()).map(|later| Lit::neg(f.chosen(later))));
            let mut removes = Vec::new();
            for side in Side::BOTH {
                if md.target.applies_to(side) {
                    removes.extend(lits(f.copy(side), &md.remove, false));
                }
            }
            // Steps already spent can only be the earlier modifications' (index order), and
            // the steps left must fit the later ones': other first steps are never useful.
            let before: u64 = mods[..m]
                .iter()
                .map(|x| x.cost)
                .fold(0, u64::saturating_add);
            let after: u64 = mods[m + 1..]
                .iter()
                .map(|x| x.cost)
                .fold(0, u64::saturating_add);
            // Priced (no budget): one action per modification, at its cost.
            let starts: Vec<Option<u64>> = match limit {
                Some(tau) if md.cost > 0 => {
                    first_steps(tau, md.cost, before, after).map(Some).collect()
                }
                _ => vec![None],
            };
            let cost = if limit.is_none() { md.cost } else { 0 };
            for start in starts {
                let mut pre = base.clone();
                let mut eff = vec![Lit::pos(f.chosen(m))];
                eff.extend(removes.iter().cloned());
                let name = match start {
                    None => format!("design{m}-{}", ident(&md.name)),
                    Some(t) => {
                        if t > 1 {
                            pre.push(Lit::pos(f.spent(t - 1)));
                        }
                        for s in t..t + md.cost {
                            pre.push(Lit::pos(f.budget(s)));
                            eff.push(Lit::neg(f.budget(s)));
                            eff.push(Lit::pos(f.spent(s)));
                        }
                        format!("design{m}-step{t}-{}", ident(&md.name))
                    }
                };
                let steps = match start {
                    None if limit.is_none() => format!("action cost {cost}"),
                    None => "no budget step".to_string(),
                    Some(t) if md.cost == 1 => format!("budget step {t}"),
                    Some(t) => format!("budget steps {t}..{}", t + md.cost - 1),
                };
                actions.push(Action {
                    name,
                    note: format!(
                        "modification `{}` (cost {}, target {}), {steps}",
                        md.name,
                        md.cost,
                        md.target.name()
                    ),
                    pre,
                    eff,
                    when: Vec::new(),
                    cost,
                });
                ids.push(m as u32);
            }
        }
        let title = match limit {
            Some(tau) => format!(
                "Design actions, cost 0: choose modifications costing exactly {tau} in total (in index order, budget steps in order); each applies its removes to the initial copies it targets."
            ),
            None => "Design actions, each at its modification's cost: choose modifications (in index order); each applies its removes to the initial copies it targets.".to_string(),
        };
        let block = Block { title, actions };
        Some((block, ids))
    }

    /// Ends the design phase: applies the chosen modifications' adds (after all removes:
    /// adds win), opens the models' phase, and marks a design found before as seen.
    pub(super) fn design_completed(&self) -> Block {
        let tau = self.budget();
        let mods = &self.job.pair.modifications;
        let f = &self.f;
        let mut pre = vec![Lit::pos(f.design_allowed())];
        pre.extend((1..=tau).map(|t| Lit::pos(f.spent(t))));
        let mut eff = vec![Lit::neg(f.design_allowed()), Lit::pos(f.human_can_act())];
        if self.job.flat {
            eff.push(Lit::pos(f.robot_can_act()));
        }
        let mut when = Vec::new();
        for (m, md) in mods.iter().enumerate() {
            let mut adds = Vec::new();
            for side in Side::BOTH {
                if md.target.applies_to(side) {
                    adds.extend(lits(f.copy(side), &md.add, true));
                }
            }
            if !adds.is_empty() {
                when.push(When {
                    cond: vec![Lit::pos(f.chosen(m))],
                    eff: adds,
                });
            }
        }
        for d in self.job.excluded {
            let cond = (0..mods.len())
                .map(|m| Lit {
                    atom: f.chosen(m),
                    pos: d.contains(m as u32),
                })
                .collect();
            when.push(When {
                cond,
                eff: vec![Lit::neg(f.unseen())],
            });
        }
        let excluded: Vec<String> = self
            .job
            .excluded
            .iter()
            .map(|d| format!("[{}]", self.job.pair.design_names(d).join(", ")))
            .collect();
        Block {
            title: "design_completed, cost 0: the whole budget spent (if there is one); the chosen modifications' adds (one conditional effect each), then one conditional effect per design found before, which deletes unseen_design.".into(),
            actions: vec![Action {
                name: "design_completed".into(),
                note: if excluded.is_empty() {
                    "no design excluded".into()
                } else {
                    format!("excluded: {}", excluded.join(" "))
                },
                pre,
                eff,
                when,
                cost: 0,
            }],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::first_steps;

    /// Against the definition: t - 1 steps spent by earlier modifications (at most
    /// `before`), the rest of the budget spent by later ones (at most `after`).
    #[test]
    fn first_steps_match_their_definition() {
        for tau in 0..8u64 {
            for c in 1..4u64 {
                for before in 0..6u64 {
                    for after in 0..6u64 {
                        let want: Vec<u64> = (1..=tau)
                            .filter(|&t| t - 1 + c <= tau)
                            .filter(|&t| t - 1 <= before && tau - (t - 1 + c) <= after)
                            .collect();
                        let got: Vec<u64> = first_steps(tau, c, before, after).collect();
                        assert_eq!(got, want, "tau {tau} c {c} before {before} after {after}");
                    }
                }
            }
        }
    }
}
