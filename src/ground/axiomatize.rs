//! Universal conditions compiled to derived predicates, as Fast Downward's translator does,
//! for the conditions whose disjunctive normal form is too large to ground.
//!
//! `(forall (?s - segment) (imply (is-blocked ?s ?t) (not (occupied ?s))))` expands, over n
//! segments, to a conjunction of n two-way disjunctions: 2^n cases in normal form. Instead it
//! becomes `(not (Aux:forall-k ?t))` with the rule
//! `(:derived (Aux:forall-k ?t) (exists (?s - segment) (and (is-blocked ?s ?t) (occupied ?s))))`,
//! whose body's normal form has one case per disjunct of the negated body, with `?s` as one
//! more parameter of the ground rule. A universal quantifier is a `forall` in positive
//! position or an `exists` in negative position.
//!
//! The auxiliary predicates are not atoms of the models the user wrote: their names start
//! with `Aux:` (upper case, which the reader never produces, so no user name can clash), and
//! the engine leaves them out of the states it reports, so that the bounds count the atoms of
//! F only (SPEC §8).

use crate::pddl::{AtomExpr, Condition, Derived, Name, Predicate, Term, Typed};

/// What names an auxiliary predicate: a prefix no PDDL name the reader returns can have.
pub const AUX_PREFIX: &str = "Aux:";

/// Whether `name` is an auxiliary predicate's.
pub fn is_aux(name: &str) -> bool {
    name.starts_with(AUX_PREFIX)
}

/// The rules and predicates a rewrite introduced.
#[derive(Default)]
pub struct AuxRules {
    pub rules: Vec<Derived>,
    pub predicates: Vec<Predicate>,
    /// The next auxiliary predicate's number (unique across both domains).
    pub next: usize,
}

/// `c` in negation normal form (`not` only on atoms and equalities) with every universal
/// quantifier replaced by a negated auxiliary atom; `scope` holds the variables bound around
/// `c` (parameters and enclosing quantifiers) with their types.
pub fn rewrite(
    c: &Condition,
    positive: bool,
    scope: &mut Vec<Typed>,
    aux: &mut AuxRules,
) -> Condition {
    let lit = |c: &Condition| {
        if positive {
            c.clone()
        } else {
            Condition::Not(Box::new(c.clone()), span_of(c))
        }
    };
    match c {
        Condition::Atom(_) | Condition::Equal(..) => lit(c),
        Condition::Not(inner, _) => rewrite(inner, !positive, scope, aux),
        Condition::And(cs, span) | Condition::Or(cs, span) => {
            let parts = cs
                .iter()
                .map(|c| rewrite(c, positive, scope, aux))
                .collect();
            if matches!(c, Condition::And(..)) == positive {
                Condition::And(parts, *span)
            } else {
                Condition::Or(parts, *span)
            }
        }
        Condition::Imply(a, b, span) => {
            let parts = vec![
                rewrite(a, !positive, scope, aux),
                rewrite(b, positive, scope, aux),
            ];
            if positive {
                Condition::Or(parts, *span)
            } else {
                Condition::And(parts, *span)
            }
        }
        Condition::Exists(vars, body, span) | Condition::Forall(vars, body, span) => {
            let existential = matches!(c, Condition::Exists(..)) == positive;
            if existential {
                let n = scope.len();
                scope.extend(vars.iter().cloned());
                let inner = rewrite(body, positive, scope, aux);
                scope.truncate(n);
                return Condition::Exists(vars.clone(), Box::new(inner), *span);
            }
            // ∀ vars. body (in this polarity) holds iff no binding of vars falsifies it.
            let free = free_in(body, vars, scope);
            let name = Name {
                name: format!("{AUX_PREFIX}forall-{}", aux.next),
                span: *span,
            };
            aux.next += 1;
            let mut rule_scope = free.clone();
            rule_scope.extend(vars.iter().cloned());
            let negated = rewrite(body, !positive, &mut rule_scope, aux);
            aux.predicates.push(Predicate {
                name: name.clone(),
                params: free.clone(),
                span: *span,
            });
            aux.rules.push(Derived {
                predicate: name.clone(),
                params: free.clone(),
                body: Condition::Exists(vars.clone(), Box::new(negated), *span),
                span: *span,
            });
            let atom = Condition::Atom(AtomExpr {
                predicate: name,
                args: free.iter().map(|t| Term::Var(t.name.clone())).collect(),
                span: *span,
            });
            Condition::Not(Box::new(atom), *span)
        }
    }
}

fn span_of(c: &Condition) -> crate::diag::Span {
    match c {
        Condition::Atom(a) => a.span,
        Condition::Equal(_, _, s)
        | Condition::Not(_, s)
        | Condition::And(_, s)
        | Condition::Or(_, s)
        | Condition::Imply(_, _, s)
        | Condition::Exists(_, _, s)
        | Condition::Forall(_, _, s) => *s,
    }
}

/// The variables of `scope` that `body` uses and `bound` does not rebind, in scope order
/// (the innermost binding of a name wins).
fn free_in(body: &Condition, bound: &[Typed], scope: &[Typed]) -> Vec<Typed> {
    let mut used = Vec::new();
    vars_of(body, &mut used);
    let mut out: Vec<Typed> = Vec::new();
    for (i, t) in scope.iter().enumerate() {
        let shadowed = scope[i + 1..].iter().any(|u| u.name.name == t.name.name);
        if shadowed
            || bound.iter().any(|b| b.name.name == t.name.name)
            || !used.contains(&t.name.name)
        {
            continue;
        }
        out.push(t.clone());
    }
    out
}

fn vars_of(c: &Condition, out: &mut Vec<String>) {
    let mut term = |t: &Term| {
        if let Term::Var(n) = t
            && !out.contains(&n.name)
        {
            out.push(n.name.clone());
        }
    };
    match c {
        Condition::Atom(a) => a.args.iter().for_each(term),
        Condition::Equal(a, b, _) => {
            term(a);
            term(b);
        }
        Condition::Not(x, _) => vars_of(x, out),
        Condition::And(cs, _) | Condition::Or(cs, _) => cs.iter().for_each(|c| vars_of(c, out)),
        Condition::Imply(a, b, _) => {
            vars_of(a, out);
            vars_of(b, out);
        }
        Condition::Exists(_, b, _) | Condition::Forall(_, b, _) => vars_of(b, out),
    }
}
