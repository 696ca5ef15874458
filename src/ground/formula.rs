//! Lifted conditions in negation normal form, and their disjunctive normal form.
//!
//! Universal quantifiers are expanded over the objects of their type; existential ones in a
//! precondition become extra parameters of the ground action (as Fast Downward's translator
//! does), elsewhere they expand into a disjunction.

use super::universe::Universe;
use crate::diag::{Diagnostic, Source, Span};
use crate::pddl::{Condition, Term, Typed};
use std::cell::Cell;
use std::sync::Arc;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LTerm {
    Var(usize),
    Obj(u32),
}

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct LAtom {
    pub predicate: u32,
    pub args: Vec<LTerm>,
}

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Lit {
    Atom(LAtom, bool),
    Eq(LTerm, LTerm, bool),
}

#[derive(Clone, Debug)]
pub enum Formula {
    Lit(Lit),
    And(Vec<Formula>),
    Or(Vec<Formula>),
}

/// Names in scope while converting: variable name to its term, and the types of variables
/// introduced as parameters.
pub struct Scope {
    pub names: Vec<(String, LTerm)>,
    pub var_types: Vec<Vec<u32>>,
    /// Whether an `exists` in positive position may become a new parameter.
    pub exists_as_params: bool,
}

impl Scope {
    pub fn new(params: &[Typed], universe: &Universe, exists_as_params: bool) -> Self {
        let mut s = Scope {
            names: Vec::new(),
            var_types: Vec::new(),
            exists_as_params,
        };
        for p in params {
            s.names
                .push((p.name.name.clone(), LTerm::Var(s.var_types.len())));
            s.var_types.push(universe.objects_of(&p.ty));
        }
        s
    }
    fn lookup(&self, name: &str) -> Option<LTerm> {
        self.names
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, t)| *t)
    }
}

/// The most disjuncts a condition may expand to before we refuse it.
pub const MAX_DISJUNCTS: usize = 4096;

/// The most literals one condition may expand to, counting each copy a quantifier makes, and
/// the most literals its disjunctive normal form may hold in all. Nested quantifiers multiply:
/// ten `forall` over two objects each make 1,024 copies of their body.
pub const MAX_LITERALS: usize = 1 << 20;

pub struct Converter<'u> {
    pub universe: &'u Universe,
    pub source: Arc<Source>,
    /// Literals made by the conversion under way, against [`MAX_LITERALS`].
    literals: Cell<usize>,
}

impl<'u> Converter<'u> {
    pub fn new(universe: &'u Universe, source: Arc<Source>) -> Self {
        Converter {
            universe,
            source,
            literals: Cell::new(0),
        }
    }

    /// One more literal made; an error at `span` past [`MAX_LITERALS`].
    fn count_literal(&self, span: Span) -> Result<(), Diagnostic> {
        let n = self.literals.get() + 1;
        self.literals.set(n);
        if n > MAX_LITERALS {
            return Err(Diagnostic::at(
                &self.source,
                span,
                format!("this condition expands to more than {MAX_LITERALS} literals"),
            )
            .label("the quantifiers around it copy it too often"));
        }
        Ok(())
    }

    /// Negation normal form of one condition, its quantifiers expanded.
    pub fn convert(
        &self,
        c: &Condition,
        positive: bool,
        scope: &mut Scope,
    ) -> Result<Formula, Diagnostic> {
        self.literals.set(0);
        self.convert_in(c, positive, scope)
    }

    pub fn term(&self, t: &Term, scope: &Scope) -> Result<LTerm, Diagnostic> {
        match t {
            Term::Var(n) => scope.lookup(&n.name).ok_or_else(|| {
                Diagnostic::at(
                    &self.source,
                    n.span,
                    format!("unbound variable `{}`", n.name),
                )
            }),
            Term::Const(n) => self
                .universe
                .object(&n.name)
                .map(LTerm::Obj)
                .ok_or_else(|| {
                    Diagnostic::at(&self.source, n.span, format!("unknown object `{}`", n.name))
                        .label("not an object or constant of this pair")
                }),
        }
    }

    fn convert_in(
        &self,
        c: &Condition,
        positive: bool,
        scope: &mut Scope,
    ) -> Result<Formula, Diagnostic> {
        Ok(match c {
            Condition::Atom(a) => {
                self.count_literal(a.span)?;
                let predicate = self.universe.predicate(&a.predicate.name).ok_or_else(|| {
                    Diagnostic::at(
                        &self.source,
                        a.predicate.span,
                        format!("unknown predicate `{}`", a.predicate.name),
                    )
                })?;
                let args = a
                    .args
                    .iter()
                    .map(|t| self.term(t, scope))
                    .collect::<Result<_, _>>()?;
                Formula::Lit(Lit::Atom(LAtom { predicate, args }, positive))
            }
            Condition::Equal(a, b, span) => Formula::Lit(Lit::Eq(
                {
                    self.count_literal(*span)?;
                    self.term(a, scope)?
                },
                self.term(b, scope)?,
                positive,
            )),
            Condition::Not(inner, _) => self.convert_in(inner, !positive, scope)?,
            Condition::And(cs, _) | Condition::Or(cs, _) => {
                // A plain loop: in unoptimised builds an iterator chain costs a dozen stack
                // frames per nesting level.
                let mut parts = Vec::with_capacity(cs.len());
                for c in cs {
                    parts.push(self.convert_in(c, positive, scope)?);
                }
                let conj = matches!(c, Condition::And(..)) == positive;
                if conj {
                    Formula::And(parts)
                } else {
                    Formula::Or(parts)
                }
            }
            Condition::Imply(a, b, _) => {
                // `a → b` is `¬a ∨ b`, converted in place: rewriting it into a new tree
                // would copy both sides at every level of a nested `imply`.
                let parts = vec![
                    self.convert_in(a, !positive, scope)?,
                    self.convert_in(b, positive, scope)?,
                ];
                if positive {
                    Formula::Or(parts)
                } else {
                    Formula::And(parts)
                }
            }
            Condition::Exists(vars, body, span) | Condition::Forall(vars, body, span) => {
                let existential = matches!(c, Condition::Exists(..)) == positive;
                if existential && scope.exists_as_params {
                    let n = scope.names.len();
                    for v in vars {
                        scope
                            .names
                            .push((v.name.name.clone(), LTerm::Var(scope.var_types.len())));
                        scope.var_types.push(self.universe.objects_of(&v.ty));
                    }
                    let f = self.convert_in(body, positive, scope)?;
                    scope.names.truncate(n);
                    f
                } else {
                    let mut parts = Vec::new();
                    self.expand(vars, body, positive, scope, *span, &mut parts)?;
                    if existential {
                        Formula::Or(parts)
                    } else {
                        Formula::And(parts)
                    }
                }
            }
        })
    }

    /// One copy of `body` per assignment of objects to `vars`.
    fn expand(
        &self,
        vars: &[Typed],
        body: &Condition,
        positive: bool,
        scope: &mut Scope,
        span: Span,
        out: &mut Vec<Formula>,
    ) -> Result<(), Diagnostic> {
        let domains: Vec<Vec<u32>> = vars
            .iter()
            .map(|v| self.universe.objects_of(&v.ty))
            .collect();
        for_each_assignment(&domains, &mut |objs| {
            let n = scope.names.len();
            for (v, &o) in vars.iter().zip(objs) {
                scope.names.push((v.name.name.clone(), LTerm::Obj(o)));
            }
            let f = self.convert_in(body, positive, scope);
            scope.names.truncate(n);
            out.push(f?);
            if out.len() > MAX_DISJUNCTS {
                return Err(Diagnostic::at(
                    &self.source,
                    span,
                    format!("this quantifier expands to more than {MAX_DISJUNCTS} cases"),
                )
                .label("too many cases"));
            }
            Ok(true)
        })
    }
}

/// Call `f` with every tuple taking one value from each list (an odometer, so a long variable
/// list costs no stack), until it returns `Ok(false)` or an error. No lists: one empty tuple.
pub fn for_each_assignment<E>(
    lists: &[Vec<u32>],
    f: &mut dyn FnMut(&[u32]) -> Result<bool, E>,
) -> Result<(), E> {
    if lists.iter().any(Vec::is_empty) {
        return Ok(());
    }
    let mut digit = vec![0usize; lists.len()];
    let mut tuple: Vec<u32> = lists.iter().map(|l| l[0]).collect();
    loop {
        if !f(&tuple)? {
            return Ok(());
        }
        let mut j = lists.len();
        loop {
            if j == 0 {
                return Ok(());
            }
            j -= 1;
            digit[j] += 1;
            if digit[j] < lists[j].len() {
                tuple[j] = lists[j][digit[j]];
                break;
            }
            digit[j] = 0;
            tuple[j] = lists[j][0];
        }
    }
}

/// Disjunctive normal form: a list of conjunctions of literals. `None` when it grows past
/// [`MAX_DISJUNCTS`].
pub fn dnf(f: &Formula) -> Option<Vec<Vec<Lit>>> {
    let d = dnf_in(f)?;
    (literals(&d) <= MAX_LITERALS).then_some(d)
}

fn literals(d: &[Vec<Lit>]) -> usize {
    d.iter().map(Vec::len).sum()
}

fn dnf_in(f: &Formula) -> Option<Vec<Vec<Lit>>> {
    match f {
        Formula::Lit(l) => Some(vec![vec![l.clone()]]),
        Formula::Or(parts) => {
            let mut out = Vec::new();
            let mut size = 0usize;
            for p in parts {
                let d = dnf_in(p)?;
                size += literals(&d);
                out.extend(d);
                if out.len() > MAX_DISJUNCTS || size > MAX_LITERALS {
                    return None;
                }
            }
            Some(out)
        }
        Formula::And(parts) => {
            let mut acc: Vec<Vec<Lit>> = vec![Vec::new()];
            let mut size = 0usize;
            for p in parts {
                let d = dnf_in(p)?;
                let d_size = literals(&d);
                // Every case of `acc` meets every case of `d`.
                size = size
                    .saturating_mul(d.len())
                    .saturating_add(acc.len().saturating_mul(d_size));
                if acc.len() * d.len() > MAX_DISJUNCTS || size > MAX_LITERALS {
                    return None;
                }
                if let [only] = d.as_slice() {
                    // One case (the usual conjunct): extend in place, not a copy per part,
                    // so a wide `and` stays linear.
                    for a in &mut acc {
                        a.extend(only.iter().cloned());
                    }
                    continue;
                }
                let mut next = Vec::with_capacity(acc.len() * d.len());
                for a in &acc {
                    for b in &d {
                        let mut c = a.clone();
                        c.extend(b.iter().cloned());
                        next.push(c);
                    }
                }
                acc = next;
            }
            Some(acc)
        }
    }
}
