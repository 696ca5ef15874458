//! Ground effects: an action's effect under one binding, with `forall` expanded and each
//! `when` condition in disjunctive normal form.

use super::formula::{self, Converter, LAtom, LTerm, Lit, Scope, dnf};
use super::join::bind;
use super::task::GroundAtom;
use super::{MEMORY_CHECK_EVERY, memory_hit};
use crate::diag::Diagnostic;
use crate::limits::{MemoryLimit, thousands};
use crate::pddl::{CostValue, Effect};
use hashbrown::HashMap;

pub(super) fn ground_atom(a: &LAtom, b: &[Option<u32>]) -> GroundAtom {
    GroundAtom {
        predicate: a.predicate,
        args: a
            .args
            .iter()
            .map(|&t| bind(t, b).unwrap_or(u32::MAX))
            .collect(),
    }
}

/// A ground effect literal under a conjunction of ground conditions.
pub(super) struct EffLit {
    pub cond: Vec<(GroundAtom, bool)>,
    pub atom: GroundAtom,
    pub add: bool,
}

pub(super) struct EffectCtx<'a> {
    pub conv: &'a Converter<'a>,
    pub cost_values: &'a HashMap<(String, Vec<u32>), i64>,
    pub use_costs: bool,
    pub memory: MemoryLimit,
}

/// Instantiate an action's effect under a binding: foralls expanded, conditions in DNF.
pub(super) fn ground_effect(
    cx: &EffectCtx,
    e: &Effect,
    scope: &mut Scope,
    cond: &[(GroundAtom, bool)],
    out: &mut Vec<EffLit>,
    cost: &mut u64,
) -> Result<(), Diagnostic> {
    let u = cx.conv.universe;
    match e {
        Effect::Add(a) | Effect::Delete(a) => {
            let f = cx
                .conv
                .convert(&crate::pddl::Condition::Atom(a.clone()), true, scope)?;
            if let formula::Formula::Lit(Lit::Atom(la, _)) = f {
                let atom = ground_atom(&la, &[]);
                out.push(EffLit {
                    cond: cond.to_vec(),
                    atom,
                    add: matches!(e, Effect::Add(_)),
                });
            }
        }
        Effect::And(es, _) => {
            for e in es {
                ground_effect(cx, e, scope, cond, out, cost)?;
            }
        }
        Effect::Forall(vars, body, _) => {
            let domains: Vec<Vec<u32>> = vars.iter().map(|v| u.objects_of(&v.ty)).collect();
            formula::for_each_assignment(&domains, &mut |objs| {
                let n = scope.names.len();
                for (v, &o) in vars.iter().zip(objs) {
                    scope.names.push((v.name.name.clone(), LTerm::Obj(o)));
                }
                let r = ground_effect(cx, body, scope, cond, out, cost);
                scope.names.truncate(n);
                r?;
                if out.len().is_multiple_of(MEMORY_CHECK_EVERY) && !cx.memory.allows(0) {
                    return Err(memory_hit(
                        cx.memory,
                        format!(
                            "after {} effects of one ground action",
                            thousands(out.len() as u64)
                        ),
                    ));
                }
                Ok(true)
            })?;
        }
        Effect::When(c, body, span) => {
            let f = cx.conv.convert(c, true, scope)?;
            let Some(disjuncts) = dnf(&f) else {
                return Err(Diagnostic::at(
                    &cx.conv.source,
                    *span,
                    "this condition has too many cases in disjunctive normal form",
                ));
            };
            for conj in disjuncts {
                let mut c2 = cond.to_vec();
                let mut ok = true;
                for lit in conj {
                    match lit {
                        Lit::Atom(a, p) => c2.push((ground_atom(&a, &[]), p)),
                        Lit::Eq(x, y, p) => ok &= (bind(x, &[]) == bind(y, &[])) == p,
                    }
                }
                if ok {
                    ground_effect(cx, body, scope, &c2, out, cost)?;
                }
            }
        }
        Effect::IncreaseCost(v, span) => {
            if !cond.is_empty() {
                return Err(Diagnostic::at(
                    &cx.conv.source,
                    *span,
                    "a cost inside `when` is not supported",
                )
                .label("conditional cost"));
            }
            if cx.use_costs {
                let n = match v {
                    CostValue::Number(n, _) => *n,
                    CostValue::Function(f) => {
                        let mut args = Vec::new();
                        for t in &f.args {
                            match cx.conv.term(t, scope)? {
                                LTerm::Obj(o) => args.push(o),
                                LTerm::Var(_) => {
                                    return Err(Diagnostic::at(
                                        &cx.conv.source,
                                        f.span,
                                        "unbound variable in a cost",
                                    ));
                                }
                            }
                        }
                        match cx
                            .cost_values
                            .get(&(f.predicate.name.clone(), args.clone()))
                        {
                            Some(v) => *v,
                            None => {
                                let shown: Vec<&str> = args
                                    .iter()
                                    .map(|&o| u.symbols.objects[o as usize].as_str())
                                    .collect();
                                return Err(Diagnostic::at(
                                    &cx.conv.source,
                                    f.span,
                                    format!(
                                        "no value for `({} {})` in the problem's `:init`",
                                        f.predicate.name,
                                        shown.join(" ")
                                    ),
                                )
                                .label("cost function undefined"));
                            }
                        }
                    }
                };
                if n < 0 {
                    return Err(
                        Diagnostic::at(&cx.conv.source, *span, "negative action cost")
                            .label("costs must be non-negative"),
                    );
                }
                *cost = cost.checked_add(n as u64).ok_or_else(|| {
                    Diagnostic::at(
                        &cx.conv.source,
                        *span,
                        "the costs of this action add up to more than 2^64 - 1",
                    )
                    .label("cost overflows")
                })?;
            }
        }
    }
    Ok(())
}
