//! Ground actions as instantiated, before the fluent table gives their atoms ids.

use super::effect::EffLit;
use super::task::{AtomId, CondEffect, GroundAction, GroundAtom};
use hashbrown::HashSet;

/// A ground action before the table fixes atom ids.
pub(super) struct RawAction {
    pub name: String,
    pub cost: u64,
    pub pre_pos: Vec<GroundAtom>,
    pub pre_neg: Vec<GroundAtom>,
    pub effs: Vec<EffLit>,
    /// From a `:derived` rule: its one effect is the head.
    pub axiom: bool,
}

impl RawAction {
    /// Drop what can never hold: negative literals on unreachable atoms are true, effects
    /// whose condition needs an unreachable atom never fire, deletes of unreachable atoms do
    /// nothing.
    pub(super) fn into_action(
        self,
        reached: &HashSet<GroundAtom>,
        id: &dyn Fn(&GroundAtom) -> AtomId,
    ) -> Option<GroundAction> {
        let ids = |v: &[GroundAtom]| -> Vec<AtomId> {
            let mut out: Vec<AtomId> = v.iter().filter(|a| reached.contains(*a)).map(id).collect();
            out.sort_unstable();
            out.dedup();
            out
        };
        if !self.pre_pos.iter().all(|a| reached.contains(a)) {
            return None;
        }
        let pre_pos = ids(&self.pre_pos);
        let pre_neg = ids(&self.pre_neg);
        if pre_pos.iter().any(|a| pre_neg.contains(a)) {
            return None;
        }
        let mut add = Vec::new();
        let mut del = Vec::new();
        let mut cond: Vec<CondEffect> = Vec::new();
        for e in self.effs {
            if !reached.contains(&e.atom) || !e.cond.iter().all(|(a, p)| !p || reached.contains(a))
            {
                continue;
            }
            let a = id(&e.atom);
            if e.cond.is_empty() {
                if e.add {
                    add.push(a)
                } else {
                    del.push(a)
                }
                continue;
            }
            let mut pos: Vec<AtomId> = e.cond.iter().filter(|l| l.1).map(|l| id(&l.0)).collect();
            let mut neg: Vec<AtomId> = e
                .cond
                .iter()
                .filter(|l| !l.1 && reached.contains(&l.0))
                .map(|l| id(&l.0))
                .collect();
            pos.sort_unstable();
            pos.dedup();
            neg.sort_unstable();
            neg.dedup();
            if pos.iter().any(|x| neg.contains(x)) {
                continue;
            }
            match cond.iter_mut().find(|c| c.pos == pos && c.neg == neg) {
                Some(c) => {
                    if e.add {
                        c.add.push(a)
                    } else {
                        c.del.push(a)
                    }
                }
                None => cond.push(CondEffect {
                    pos,
                    neg,
                    add: if e.add { vec![a] } else { vec![] },
                    del: if e.add { vec![] } else { vec![a] },
                }),
            }
        }
        for v in [&mut add, &mut del] {
            v.sort_unstable();
            v.dedup();
        }
        for c in &mut cond {
            c.add.sort_unstable();
            c.add.dedup();
            c.del.sort_unstable();
            c.del.dedup();
        }
        Some(GroundAction {
            name: self.name,
            cost: self.cost,
            pre_pos,
            pre_neg,
            add,
            del,
            cond,
        })
    }
}
