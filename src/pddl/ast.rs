//! The lifted PDDL syntax tree. Every node keeps its source span.

use crate::diag::{Source, Span};
use std::sync::Arc;

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Name {
    /// Lower-cased (PDDL is case-insensitive).
    pub name: String,
    pub span: Span,
}

/// A type expression: one type, or `(either t1 t2 ...)`.
#[derive(Clone, Debug)]
pub struct TypeRef {
    pub alternatives: Vec<Name>,
}

/// `x y - t` in a typed list: one entry per name.
#[derive(Clone, Debug)]
pub struct Typed {
    pub name: Name,
    pub ty: TypeRef,
}

#[derive(Clone, Debug)]
pub enum Term {
    Var(Name),
    Const(Name),
}

impl Term {
    pub fn name(&self) -> &Name {
        match self {
            Term::Var(n) | Term::Const(n) => n,
        }
    }
}

#[derive(Clone, Debug)]
pub struct AtomExpr {
    pub predicate: Name,
    pub args: Vec<Term>,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum Condition {
    Atom(AtomExpr),
    Equal(Term, Term, Span),
    Not(Box<Condition>, Span),
    And(Vec<Condition>, Span),
    Or(Vec<Condition>, Span),
    Imply(Box<Condition>, Box<Condition>, Span),
    Exists(Vec<Typed>, Box<Condition>, Span),
    Forall(Vec<Typed>, Box<Condition>, Span),
}

#[derive(Clone, Debug)]
pub enum CostValue {
    Number(i64, Span),
    /// A static numeric fluent, e.g. `(road-length ?from ?to)`, looked up in the init.
    Function(AtomExpr),
}

#[derive(Clone, Debug)]
pub enum Effect {
    Add(AtomExpr),
    Delete(AtomExpr),
    And(Vec<Effect>, Span),
    Forall(Vec<Typed>, Box<Effect>, Span),
    When(Condition, Box<Effect>, Span),
    IncreaseCost(CostValue, Span),
}

#[derive(Clone, Debug)]
pub struct Predicate {
    pub name: Name,
    pub params: Vec<Typed>,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Action {
    pub name: Name,
    pub params: Vec<Typed>,
    pub precondition: Option<Condition>,
    pub effect: Option<Effect>,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Domain {
    pub source: Arc<Source>,
    pub name: Name,
    pub requirements: Vec<Name>,
    /// Each declared type with its parent(s); `object` is implicit.
    pub types: Vec<Typed>,
    pub constants: Vec<Typed>,
    pub predicates: Vec<Predicate>,
    pub functions: Vec<Predicate>,
    pub actions: Vec<Action>,
    /// `(:derived (p ?x ...) φ)` rules, in the order written.
    pub derived: Vec<Derived>,
}

/// A derived predicate's rule: `(p ?x ...)` holds in a state where `body` does (stratified
/// axioms, evaluated after every action as Fast Downward's axiom evaluator does).
#[derive(Clone, Debug)]
pub struct Derived {
    pub predicate: Name,
    pub params: Vec<Typed>,
    pub body: Condition,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct InitFunction {
    pub function: AtomExpr,
    pub value: i64,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Problem {
    pub source: Arc<Source>,
    pub name: Name,
    pub domain_name: Name,
    pub objects: Vec<Typed>,
    pub init: Vec<AtomExpr>,
    pub init_functions: Vec<InitFunction>,
    pub goal: Option<Condition>,
    /// Span of the `(:goal ...)` section, for messages about the goal as a whole.
    pub goal_span: Span,
    pub metric_minimize_total_cost: bool,
}
