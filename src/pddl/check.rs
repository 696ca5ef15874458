//! Semantic checks after parsing: declared types, unique names, and what action bodies use.

use super::ast::*;
use crate::diag::{Diagnostic, Source, Span, did_you_mean};
use hashbrown::{HashMap, HashSet};
use std::sync::Arc;

/// Where the checks put their diagnostics.
struct Checker<'a> {
    src: &'a Arc<Source>,
    errors: &'a mut Vec<Diagnostic>,
}

impl Checker<'_> {
    fn err(&mut self, span: Span, msg: impl Into<String>, label: impl Into<String>) {
        self.errors
            .push(Diagnostic::at(self.src, span, msg).label(label));
    }
}

/// The semantic checks of a problem: each object declared once.
pub(super) fn check_problem(src: &Arc<Source>, pr: &Problem, errors: &mut Vec<Diagnostic>) {
    let p = &mut Checker { src, errors };
    duplicates(p, "object", pr.objects.iter().map(|t| &t.name));
}

/// A name declared twice in one list is an error at the second, pointing at the first: two
/// actions `move` would print plans nobody can tell apart.
fn duplicates<'n>(p: &mut Checker, what: &str, names: impl Iterator<Item = &'n Name>) {
    let mut first: HashMap<&str, Span> = HashMap::new();
    for n in names {
        match first.get(n.name.as_str()) {
            Some(&at) => p.errors.push(
                Diagnostic::at(
                    p.src,
                    n.span,
                    format!("{what} `{}` is declared twice", n.name),
                )
                .label("second declaration")
                .note(p.src, at, "first declared here"),
            ),
            None => {
                first.insert(&n.name, n.span);
            }
        }
    }
}

/// Names, arities and variables in a domain's action bodies.
/// Every type named in the domain is declared (or `object`).
fn check_types(p: &mut Checker, d: &Domain) {
    let mut known: Vec<&str> = vec!["object"];
    for t in &d.types {
        known.push(&t.name.name);
        known.extend(t.ty.alternatives.iter().map(|n| n.name.as_str()));
    }
    // Parents named in `:types` count as declared (PDDL allows `a b - c` with c implicit).
    let mut lists: Vec<&[Typed]> = vec![&d.constants];
    lists.extend(d.predicates.iter().map(|pr| pr.params.as_slice()));
    lists.extend(d.actions.iter().map(|a| a.params.as_slice()));
    fn cond_vars<'a>(c: &'a Condition, out: &mut Vec<&'a [Typed]>) {
        match c {
            Condition::Exists(v, b, _) | Condition::Forall(v, b, _) => {
                out.push(v);
                cond_vars(b, out);
            }
            Condition::Not(b, _) => cond_vars(b, out),
            Condition::And(cs, _) | Condition::Or(cs, _) => {
                cs.iter().for_each(|c| cond_vars(c, out))
            }
            Condition::Imply(a, b, _) => {
                cond_vars(a, out);
                cond_vars(b, out);
            }
            Condition::Atom(_) | Condition::Equal(..) => {}
        }
    }
    fn eff_vars<'a>(e: &'a Effect, out: &mut Vec<&'a [Typed]>) {
        match e {
            Effect::Forall(v, b, _) => {
                out.push(v);
                eff_vars(b, out);
            }
            Effect::When(c, b, _) => {
                cond_vars(c, out);
                eff_vars(b, out);
            }
            Effect::And(es, _) => es.iter().for_each(|e| eff_vars(e, out)),
            _ => {}
        }
    }
    for a in &d.actions {
        if let Some(c) = &a.precondition {
            cond_vars(c, &mut lists);
        }
        if let Some(e) = &a.effect {
            eff_vars(e, &mut lists);
        }
    }
    for list in lists {
        for t in list {
            for ty in &t.ty.alternatives {
                if !known.contains(&ty.name.as_str()) {
                    let msg = match did_you_mean(&ty.name, known.iter().copied()) {
                        Some(m) => format!("unknown type `{}` (did you mean `{m}`?)", ty.name),
                        None => format!("unknown type `{}`", ty.name),
                    };
                    p.err(ty.span, msg, "not declared in `:types`");
                }
            }
        }
    }
}

/// The semantic checks of a domain: types, duplicate names, and the predicates, arities and
/// variables used in action bodies.
pub(super) fn check_domain(src: &Arc<Source>, d: &Domain, errors: &mut Vec<Diagnostic>) {
    let p = &mut Checker { src, errors };
    check_types(p, d);
    // A type may be declared again with another parent (that is how a type gets two), so
    // only these lists must hold each name once.
    duplicates(p, "constant", d.constants.iter().map(|t| &t.name));
    duplicates(p, "predicate", d.predicates.iter().map(|t| &t.name));
    duplicates(p, "action", d.actions.iter().map(|a| &a.name));
    for a in &d.actions {
        duplicates(p, "parameter", a.params.iter().map(|t| &t.name));
    }
    let preds: HashMap<&str, usize> = d
        .predicates
        .iter()
        .map(|pr| (pr.name.name.as_str(), pr.params.len()))
        .collect();
    let consts: HashSet<&str> = d.constants.iter().map(|c| c.name.name.as_str()).collect();
    for a in &d.actions {
        let mut scope: Vec<&str> = a.params.iter().map(|t| t.name.name.as_str()).collect();
        if let Some(c) = &a.precondition {
            check_condition(p, c, &preds, &consts, &mut scope);
        }
        if let Some(e) = &a.effect {
            check_effect(p, e, &preds, &consts, &mut scope);
        }
    }
    check_derived(p, d, &preds, &consts);
}

/// A derived predicate is declared, its rule's head has its arity, and no action changes it
/// (its value follows from the other atoms).
fn check_derived(
    p: &mut Checker,
    d: &Domain,
    preds: &HashMap<&str, usize>,
    consts: &HashSet<&str>,
) {
    let derived: HashSet<&str> = d
        .derived
        .iter()
        .map(|r| r.predicate.name.as_str())
        .collect();
    for r in &d.derived {
        duplicates(p, "parameter", r.params.iter().map(|t| &t.name));
        match preds.get(r.predicate.name.as_str()) {
            None => p.err(
                r.predicate.span,
                format!("derived predicate `{}` is not declared", r.predicate.name),
                "declare it in `:predicates`",
            ),
            Some(&n) if n != r.params.len() => p.err(
                r.predicate.span,
                format!(
                    "`{}` takes {n} argument(s), the rule's head has {}",
                    r.predicate.name,
                    r.params.len()
                ),
                "wrong number of arguments",
            ),
            _ => {}
        }
        let mut scope: Vec<&str> = r.params.iter().map(|t| t.name.name.as_str()).collect();
        check_condition(p, &r.body, preds, consts, &mut scope);
    }
    for a in &d.actions {
        let mut changed = Vec::new();
        if let Some(e) = &a.effect {
            effect_atoms(e, &mut changed);
        }
        for at in changed
            .into_iter()
            .filter(|at| derived.contains(at.predicate.name.as_str()))
        {
            p.err(
                at.span,
                format!(
                    "`{}` is a derived predicate: no action may change it",
                    at.predicate.name
                ),
                "its value follows from its `:derived` rules",
            );
        }
    }
}

fn effect_atoms<'d>(e: &'d Effect, out: &mut Vec<&'d AtomExpr>) {
    match e {
        Effect::Add(a) | Effect::Delete(a) => out.push(a),
        Effect::And(es, _) => es.iter().for_each(|e| effect_atoms(e, out)),
        Effect::Forall(_, e, _) | Effect::When(_, e, _) => effect_atoms(e, out),
        Effect::IncreaseCost(..) => {}
    }
}

fn check_atom(
    p: &mut Checker,
    atom: &AtomExpr,
    preds: &HashMap<&str, usize>,
    consts: &HashSet<&str>,
    scope: &[&str],
) {
    match preds.get(atom.predicate.name.as_str()) {
        None => {
            let mut d = Diagnostic::at(
                p.src,
                atom.predicate.span,
                format!("unknown predicate `{}`", atom.predicate.name),
            )
            .label("not declared in `:predicates`");
            if let Some(m) = did_you_mean(&atom.predicate.name, preds.keys().copied()) {
                d.message = format!(
                    "unknown predicate `{}` (did you mean `{m}`?)",
                    atom.predicate.name
                );
            }
            p.errors.push(d);
        }
        Some(&n) if n != atom.args.len() => p.err(
            atom.span,
            format!(
                "`{}` takes {n} argument(s), found {}",
                atom.predicate.name,
                atom.args.len()
            ),
            "wrong number of arguments",
        ),
        _ => {}
    }
    for t in &atom.args {
        check_term(p, t, consts, scope);
    }
}

fn check_term(p: &mut Checker, t: &Term, consts: &HashSet<&str>, scope: &[&str]) {
    match t {
        Term::Var(n) if !scope.contains(&n.name.as_str()) => p.err(
            n.span,
            format!("unbound variable `{}`", n.name),
            "not a parameter or quantified variable",
        ),
        Term::Const(n) if !consts.contains(&n.name.as_str()) => {
            let mut msg = format!("unknown constant `{}`", n.name);
            if let Some(m) = did_you_mean(&n.name, consts.iter().copied()) {
                msg = format!("{msg} (did you mean `{m}`?)");
            }
            p.err(n.span, msg, "not declared in `:constants`")
        }
        _ => {}
    }
}

fn check_condition<'d>(
    p: &mut Checker,
    c: &'d Condition,
    preds: &HashMap<&str, usize>,
    consts: &HashSet<&str>,
    scope: &mut Vec<&'d str>,
) {
    match c {
        Condition::Atom(a) => check_atom(p, a, preds, consts, scope),
        Condition::Equal(a, b, _) => {
            check_term(p, a, consts, scope);
            check_term(p, b, consts, scope);
        }
        Condition::Not(c, _) => check_condition(p, c, preds, consts, scope),
        Condition::And(cs, _) | Condition::Or(cs, _) => {
            for c in cs {
                check_condition(p, c, preds, consts, scope);
            }
        }
        Condition::Imply(a, b, _) => {
            check_condition(p, a, preds, consts, scope);
            check_condition(p, b, preds, consts, scope);
        }
        Condition::Exists(vars, body, _) | Condition::Forall(vars, body, _) => {
            let n = scope.len();
            scope.extend(vars.iter().map(|v| v.name.name.as_str()));
            check_condition(p, body, preds, consts, scope);
            scope.truncate(n);
        }
    }
}

fn check_effect<'d>(
    p: &mut Checker,
    e: &'d Effect,
    preds: &HashMap<&str, usize>,
    consts: &HashSet<&str>,
    scope: &mut Vec<&'d str>,
) {
    match e {
        Effect::Add(a) | Effect::Delete(a) => check_atom(p, a, preds, consts, scope),
        Effect::And(es, _) => {
            for e in es {
                check_effect(p, e, preds, consts, scope);
            }
        }
        Effect::Forall(vars, body, _) => {
            let n = scope.len();
            scope.extend(vars.iter().map(|v| v.name.name.as_str()));
            check_effect(p, body, preds, consts, scope);
            scope.truncate(n);
        }
        Effect::When(c, body, _) => {
            check_condition(p, c, preds, consts, scope);
            check_effect(p, body, preds, consts, scope);
        }
        Effect::IncreaseCost(CostValue::Function(f), _) => {
            for t in &f.args {
                check_term(p, t, consts, scope);
            }
        }
        Effect::IncreaseCost(..) => {}
    }
}
