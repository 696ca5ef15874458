//! From s-expressions to the lifted syntax tree, collecting every error on the way.

use super::ast::*;
use super::sexp::{self, Sexp};
use crate::diag::{Diagnostic, Diagnostics, Source, Span};
use std::sync::Arc;

/// Requirements this reader understands; anything else is refused by name.
pub const SUPPORTED_REQUIREMENTS: &[&str] = &[
    ":strips",
    ":typing",
    ":negative-preconditions",
    ":equality",
    ":disjunctive-preconditions",
    ":existential-preconditions",
    ":universal-preconditions",
    ":quantified-preconditions",
    ":conditional-effects",
    ":action-costs",
    ":adl",
    ":derived-predicates",
];

struct Parser<'a> {
    src: &'a Arc<Source>,
    errors: Vec<Diagnostic>,
}

impl<'a> Parser<'a> {
    fn err(&mut self, span: Span, msg: impl Into<String>, label: impl Into<String>) {
        self.errors
            .push(Diagnostic::at(self.src, span, msg).label(label));
    }

    fn name(&mut self, s: &Sexp, what: &str) -> Option<Name> {
        match s {
            Sexp::Atom(a, span) if !a.starts_with('?') && !a.starts_with(':') => Some(Name {
                name: a.clone(),
                span: *span,
            }),
            _ => {
                self.err(
                    s.span(),
                    format!("expected {what}"),
                    format!("expected {what} here"),
                );
                None
            }
        }
    }

    /// `a b - t c - (either u v) d` ; `vars` says whether entries must be `?variables`.
    fn typed_list(&mut self, items: &[Sexp], vars: bool) -> Vec<Typed> {
        let mut out = Vec::new();
        let mut pending: Vec<Name> = Vec::new();
        let mut i = 0;
        while i < items.len() {
            let it = &items[i];
            if it.as_atom() == Some("-") {
                let Some(ty_sexp) = items.get(i + 1) else {
                    self.err(it.span(), "expected a type after `-`", "type missing");
                    break;
                };
                let ty = self.type_ref(ty_sexp);
                if pending.is_empty() {
                    self.err(it.span(), "`-` with no names before it", "nothing to type");
                }
                for n in pending.drain(..) {
                    out.push(Typed {
                        name: n,
                        ty: ty.clone(),
                    });
                }
                i += 2;
                continue;
            }
            match it {
                Sexp::Atom(a, span) if vars == a.starts_with('?') && !a.starts_with(':') => pending
                    .push(Name {
                        name: a.clone(),
                        span: *span,
                    }),
                _ => {
                    let what = if vars { "a `?variable`" } else { "a name" };
                    self.err(
                        it.span(),
                        format!("expected {what}"),
                        format!("expected {what} here"),
                    );
                }
            }
            i += 1;
        }
        let object = TypeRef {
            alternatives: vec![Name {
                name: "object".into(),
                span: Span::default(),
            }],
        };
        for n in pending {
            out.push(Typed {
                name: n,
                ty: object.clone(),
            });
        }
        out
    }

    fn type_ref(&mut self, s: &Sexp) -> TypeRef {
        match s {
            Sexp::List(items, span) if s.head() == Some("either") => {
                let alts: Vec<Name> = items[1..]
                    .iter()
                    .filter_map(|t| self.name(t, "a type name"))
                    .collect();
                if alts.is_empty() {
                    self.err(*span, "`either` needs at least one type", "empty `either`");
                }
                TypeRef { alternatives: alts }
            }
            _ => TypeRef {
                alternatives: self.name(s, "a type name").into_iter().collect(),
            },
        }
    }

    fn term(&mut self, s: &Sexp) -> Option<Term> {
        match s {
            Sexp::Atom(a, span) if a.starts_with('?') => {
                if a.len() == 1 {
                    self.err(*span, "`?` with no variable name", "expected `?name`");
                    return None;
                }
                Some(Term::Var(Name {
                    name: a.clone(),
                    span: *span,
                }))
            }
            Sexp::Atom(a, span) if !a.starts_with(':') => Some(Term::Const(Name {
                name: a.clone(),
                span: *span,
            })),
            _ => {
                self.err(
                    s.span(),
                    "expected a `?variable` or an object name",
                    "expected a term",
                );
                None
            }
        }
    }

    fn atom(&mut self, s: &Sexp) -> Option<AtomExpr> {
        let Sexp::List(items, span) = s else {
            self.err(
                s.span(),
                "expected an atom like `(predicate arg ...)`",
                "expected `(`",
            );
            return None;
        };
        let Some(first) = items.first() else {
            self.err(*span, "empty `()` where an atom was expected", "empty list");
            return None;
        };
        let predicate = self.name(first, "a predicate name")?;
        let args = items[1..]
            .iter()
            .map(|a| self.term(a))
            .collect::<Option<Vec<_>>>()?;
        Some(AtomExpr {
            predicate,
            args,
            span: *span,
        })
    }

    fn condition(&mut self, s: &Sexp) -> Option<Condition> {
        let Sexp::List(items, span) = s else {
            self.err(
                s.span(),
                "expected a condition in parentheses",
                "expected `(`",
            );
            return None;
        };
        let span = *span;
        match s.head() {
            Some("and") => Some(Condition::And(self.conditions(&items[1..]), span)),
            Some("or") => Some(Condition::Or(self.conditions(&items[1..]), span)),
            Some("not") => {
                if items.len() != 2 {
                    self.err(span, "`not` takes exactly one condition", "here");
                    return None;
                }
                Some(Condition::Not(Box::new(self.condition(&items[1])?), span))
            }
            Some("imply") => {
                if items.len() != 3 {
                    self.err(span, "`imply` takes two conditions", "here");
                    return None;
                }
                let a = self.condition(&items[1]);
                let b = self.condition(&items[2]);
                Some(Condition::Imply(Box::new(a?), Box::new(b?), span))
            }
            Some(q @ ("exists" | "forall")) => {
                let q = q.to_string();
                if items.len() != 3 {
                    self.err(
                        span,
                        format!("`{q}` takes a variable list and a condition"),
                        "here",
                    );
                    return None;
                }
                let vars = match items[1].as_list() {
                    Some(l) => self.typed_list(l, true),
                    None => {
                        self.err(
                            items[1].span(),
                            "expected a variable list `(?x - type ...)`",
                            "here",
                        );
                        return None;
                    }
                };
                let body = Box::new(self.condition(&items[2])?);
                Some(if q == "exists" {
                    Condition::Exists(vars, body, span)
                } else {
                    Condition::Forall(vars, body, span)
                })
            }
            Some("=") => {
                if items.len() != 3 {
                    self.err(span, "`=` compares exactly two terms", "here");
                    return None;
                }
                let a = self.term(&items[1]);
                let b = self.term(&items[2]);
                Some(Condition::Equal(a?, b?, span))
            }
            Some(op @ ("<" | ">" | "<=" | ">=")) => {
                self.err(
                    span,
                    format!("numeric comparison `{op}` is not supported"),
                    "numeric fluents are not supported",
                );
                None
            }
            _ => self.atom(s).map(Condition::Atom),
        }
    }

    fn conditions(&mut self, items: &[Sexp]) -> Vec<Condition> {
        // A plain loop: in unoptimised builds an iterator chain costs several stack frames
        // per nesting level.
        let mut out = Vec::with_capacity(items.len());
        for c in items {
            if let Some(c) = self.condition(c) {
                out.push(c);
            }
        }
        out
    }

    fn effect(&mut self, s: &Sexp) -> Option<Effect> {
        let Sexp::List(items, span) = s else {
            self.err(
                s.span(),
                "expected an effect in parentheses",
                "expected `(`",
            );
            return None;
        };
        let span = *span;
        match s.head() {
            Some("and") => Some(Effect::And(
                items[1..].iter().filter_map(|e| self.effect(e)).collect(),
                span,
            )),
            Some("not") => {
                if items.len() != 2 {
                    self.err(span, "`not` takes exactly one atom", "here");
                    return None;
                }
                Some(Effect::Delete(self.atom(&items[1])?))
            }
            Some("forall") => {
                if items.len() != 3 {
                    self.err(span, "`forall` takes a variable list and an effect", "here");
                    return None;
                }
                let Some(l) = items[1].as_list() else {
                    self.err(
                        items[1].span(),
                        "expected a variable list `(?x - type ...)`",
                        "here",
                    );
                    return None;
                };
                let vars = self.typed_list(l, true);
                Some(Effect::Forall(
                    vars,
                    Box::new(self.effect(&items[2])?),
                    span,
                ))
            }
            Some("when") => {
                if items.len() != 3 {
                    self.err(span, "`when` takes a condition and an effect", "here");
                    return None;
                }
                let c = self.condition(&items[1]);
                let e = self.effect(&items[2]);
                Some(Effect::When(c?, Box::new(e?), span))
            }
            Some("increase") => {
                if items.len() != 3 || items[1].head() != Some("total-cost") {
                    self.err(
                        span,
                        "only `(increase (total-cost) N)` is supported",
                        "numeric effect",
                    );
                    return None;
                }
                let value = match &items[2] {
                    Sexp::Atom(a, sp) => match a.parse::<i64>() {
                        Ok(n) if n >= 0 => CostValue::Number(n, *sp),
                        _ => {
                            self.err(
                                *sp,
                                format!("expected a non-negative integer cost, found `{a}`"),
                                "cost",
                            );
                            return None;
                        }
                    },
                    l @ Sexp::List(..) => CostValue::Function(self.atom(l)?),
                };
                Some(Effect::IncreaseCost(value, span))
            }
            Some(op @ ("decrease" | "assign" | "scale-up" | "scale-down")) => {
                self.err(
                    span,
                    format!("numeric effect `{op}` is not supported"),
                    "only (increase (total-cost) N)",
                );
                None
            }
            _ => self.atom(s).map(Effect::Add),
        }
    }

    fn requirements(&mut self, items: &[Sexp]) -> Vec<Name> {
        let mut out = Vec::new();
        for it in items {
            match it {
                Sexp::Atom(a, span) if a.starts_with(':') => {
                    if !SUPPORTED_REQUIREMENTS.contains(&a.as_str()) {
                        self.errors.push(
                            Diagnostic::at(self.src, *span, format!("`{a}` is not supported"))
                                .label("unsupported requirement")
                                .help(format!("gsd reads {}", SUPPORTED_REQUIREMENTS.join(" "))),
                        );
                    }
                    out.push(Name {
                        name: a.clone(),
                        span: *span,
                    });
                }
                _ => self.err(it.span(), "expected a requirement like `:strips`", "here"),
            }
        }
        out
    }

    fn predicate_decls(&mut self, items: &[Sexp]) -> Vec<Predicate> {
        let mut out = Vec::new();
        for it in items {
            let Sexp::List(l, span) = it else {
                self.err(it.span(), "expected `(name ?x ...)`", "here");
                continue;
            };
            let Some(first) = l.first() else {
                self.err(*span, "empty predicate declaration", "here");
                continue;
            };
            if let Some(name) = self.name(first, "a predicate name") {
                // `(in ?obj ?obj)` (Logistics) declares one variable twice: the arity is what
                // counts, so the names are not checked for uniqueness here.
                let params = self.typed_list(&l[1..], true);
                out.push(Predicate {
                    name,
                    params,
                    span: *span,
                });
            }
        }
        out
    }

    /// `(:derived (p ?x - t ...) φ)`.
    fn derived(&mut self, items: &[Sexp], span: Span) -> Option<Derived> {
        let (Some(head), Some(body)) = (items.get(1), items.get(2)) else {
            self.err(span, "expected `(:derived (p ?x ...) condition)`", "here");
            return None;
        };
        if let Some(extra) = items.get(3) {
            self.err(
                extra.span(),
                "a `:derived` rule has one head and one condition",
                "unexpected",
            );
        }
        let Some(l) = head.as_list().filter(|l| !l.is_empty()) else {
            self.err(
                head.span(),
                "expected the derived atom `(p ?x ...)`",
                "here",
            );
            return None;
        };
        let predicate = self.name(&l[0], "a predicate name")?;
        let params = self.typed_list(&l[1..], true);
        let body = self.condition(body)?;
        Some(Derived {
            predicate,
            params,
            body,
            span,
        })
    }

    fn action(&mut self, items: &[Sexp], span: Span) -> Option<Action> {
        let name = self.name(items.get(1)?, "an action name")?;
        let mut action = Action {
            name,
            params: Vec::new(),
            precondition: None,
            effect: None,
            span,
        };
        let mut i = 2;
        while i < items.len() {
            let key = &items[i];
            let Some(k) = key.as_atom().filter(|k| k.starts_with(':')) else {
                self.err(
                    key.span(),
                    "expected `:parameters`, `:precondition` or `:effect`",
                    "here",
                );
                i += 1;
                continue;
            };
            let Some(value) = items.get(i + 1) else {
                self.err(key.span(), format!("`{k}` has no value"), "value missing");
                break;
            };
            match k {
                ":parameters" => match value.as_list() {
                    Some(l) => action.params = self.typed_list(l, true),
                    None => self.err(value.span(), "expected `(?x - type ...)`", "here"),
                },
                ":precondition" => {
                    // `()` is an empty precondition.
                    if value.as_list().is_some_and(<[Sexp]>::is_empty) {
                        action.precondition = None;
                    } else {
                        action.precondition = self.condition(value);
                    }
                }
                ":effect" => {
                    if !value.as_list().is_some_and(<[Sexp]>::is_empty) {
                        action.effect = self.effect(value);
                    }
                }
                other => self.err(
                    key.span(),
                    format!("unknown action key `{other}`"),
                    "expected `:parameters`, `:precondition` or `:effect`",
                ),
            }
            i += 2;
        }
        Some(action)
    }
}

fn define_body<'s>(p: &mut Parser, top: &'s [Sexp], kind: &str) -> Option<(&'s [Sexp], Span)> {
    let mut found = None;
    for t in top {
        if t.head() == Some("define") {
            if found.is_some() {
                p.err(
                    t.span(),
                    "a second `(define ...)` in one file",
                    "only one is read",
                );
            } else {
                found = Some(t);
            }
        } else {
            p.err(
                t.span(),
                "expected `(define ...)`",
                "outside the definition",
            );
        }
    }
    let Some(def) = found else {
        p.errors.push(Diagnostic::at(
            p.src,
            Span::new(0, 0),
            format!("no `(define ({kind} ...))` in this file"),
        ));
        return None;
    };
    let items = def.as_list()?;
    match items.get(1) {
        Some(h) if h.head() == Some(kind) => Some((items, def.span())),
        Some(h) => {
            p.err(h.span(), format!("expected `({kind} NAME)`"), "here");
            None
        }
        None => {
            p.err(
                def.span(),
                format!("expected `({kind} NAME)` after `define`"),
                "here",
            );
            None
        }
    }
}

fn header_name(p: &mut Parser, header: &Sexp, kind: &str) -> Option<Name> {
    let l = header.as_list()?;
    match l.get(1) {
        Some(n) => p.name(n, &format!("a {kind} name")),
        None => {
            p.err(
                header.span(),
                format!("`({kind})` needs a name"),
                "name missing",
            );
            None
        }
    }
}

pub fn parse_domain(src: &Arc<Source>) -> Result<Domain, Diagnostics> {
    let (top, errors) = sexp::read(src);
    let mut p = Parser { src, errors };
    let domain = (|| {
        let (items, _) = define_body(&mut p, &top, "domain")?;
        let name = header_name(&mut p, &items[1], "domain")?;
        let mut d = Domain {
            source: src.clone(),
            name,
            requirements: Vec::new(),
            types: Vec::new(),
            constants: Vec::new(),
            predicates: Vec::new(),
            functions: Vec::new(),
            actions: Vec::new(),
            derived: Vec::new(),
        };
        for sec in &items[2..] {
            let Sexp::List(l, span) = sec else {
                p.err(
                    sec.span(),
                    "expected a section like `(:predicates ...)`",
                    "here",
                );
                continue;
            };
            match sec.head() {
                Some(":requirements") => d.requirements.extend(p.requirements(&l[1..])),
                Some(":types") => d.types.extend(p.typed_list(&l[1..], false)),
                Some(":constants") => d.constants.extend(p.typed_list(&l[1..], false)),
                Some(":predicates") => d.predicates.extend(p.predicate_decls(&l[1..])),
                Some(":functions") => {
                    // Only `(total-cost)` and static cost functions are meaningful; typed
                    // function lists may carry `- number`.
                    let decls: Vec<Sexp> = l[1..]
                        .iter()
                        .enumerate()
                        .filter(|(i, s)| {
                            s.as_atom() != Some("-") && !(*i > 0 && l[*i].as_atom() == Some("-"))
                        })
                        .map(|(_, s)| s.clone())
                        .collect();
                    d.functions.extend(p.predicate_decls(&decls));
                }
                Some(":action") => {
                    if let Some(a) = p.action(l, *span) {
                        d.actions.push(a);
                    }
                }
                Some(":derived") => {
                    if let Some(r) = p.derived(l, *span) {
                        d.derived.push(r);
                    }
                }
                Some(k @ (":durative-action" | ":process" | ":event")) => {
                    let k = k.to_string();
                    p.err(
                        *span,
                        format!("`{k}` is not supported"),
                        "gsd reads classical STRIPS/ADL actions",
                    );
                }
                Some(other) => {
                    let other = other.to_string();
                    p.err(*span, format!("unknown domain section `{other}`"), "expected :requirements, :types, :constants, :predicates, :functions, :action or :derived");
                }
                None => p.err(*span, "expected a section like `(:predicates ...)`", "here"),
            }
        }
        Some(d)
    })();
    if let Some(d) = &domain {
        super::check::check_domain(src, d, &mut p.errors);
    }
    match domain {
        Some(d) if p.errors.is_empty() => Ok(d),
        _ => Err(Diagnostics(p.errors)),
    }
}

pub fn parse_problem(src: &Arc<Source>) -> Result<Problem, Diagnostics> {
    let (top, errors) = sexp::read(src);
    let mut p = Parser { src, errors };
    let problem = (|| {
        let (items, def_span) = define_body(&mut p, &top, "problem")?;
        let name = header_name(&mut p, &items[1], "problem")?;
        let mut pr = Problem {
            source: src.clone(),
            name,
            domain_name: Name {
                name: String::new(),
                span: def_span,
            },
            objects: Vec::new(),
            init: Vec::new(),
            init_functions: Vec::new(),
            goal: None,
            goal_span: def_span,
            metric_minimize_total_cost: false,
        };
        let mut saw_goal = false;
        for sec in &items[2..] {
            let Sexp::List(l, span) = sec else {
                p.err(sec.span(), "expected a section like `(:init ...)`", "here");
                continue;
            };
            match sec.head() {
                Some(":domain") => {
                    if let Some(n) = l.get(1).and_then(|n| p.name(n, "a domain name")) {
                        pr.domain_name = n;
                    }
                }
                Some(":requirements") => {
                    p.requirements(&l[1..]);
                }
                Some(":objects") => pr.objects.extend(p.typed_list(&l[1..], false)),
                Some(":init") => {
                    for a in &l[1..] {
                        if a.head() == Some("=") {
                            let fl = a.as_list().unwrap_or(&[]);
                            let value = fl
                                .get(2)
                                .and_then(|v| v.as_atom())
                                .and_then(|v| v.parse::<i64>().ok());
                            match (fl.get(1).and_then(|f| p.atom(f)), value) {
                                (Some(function), Some(value)) if fl.len() == 3 => {
                                    pr.init_functions.push(InitFunction {
                                        function,
                                        value,
                                        span: a.span(),
                                    })
                                }
                                _ => p.err(
                                    a.span(),
                                    "expected `(= (function args...) INTEGER)`",
                                    "here",
                                ),
                            }
                        } else if a.head() == Some("not") {
                            // Closed world: a negative literal in the init says nothing new.
                        } else if let Some(atom) = p.atom(a) {
                            if let Some(v) = atom.args.iter().find(|t| matches!(t, Term::Var(_))) {
                                p.err(
                                    v.name().span,
                                    "variables are not allowed in `:init`",
                                    "expected an object",
                                );
                            } else {
                                pr.init.push(atom);
                            }
                        }
                    }
                }
                Some(":goal") => {
                    saw_goal = true;
                    pr.goal_span = *span;
                    match l.get(1) {
                        Some(g) if l.len() == 2 => pr.goal = p.condition(g),
                        _ => p.err(*span, "`:goal` takes exactly one condition", "here"),
                    }
                }
                Some(":metric") => {
                    let ok = l.get(1).and_then(Sexp::as_atom) == Some("minimize")
                        && l.get(2).and_then(Sexp::head) == Some("total-cost")
                        && l.len() == 3;
                    if ok {
                        pr.metric_minimize_total_cost = true;
                    } else {
                        p.err(
                            *span,
                            "only `(:metric minimize (total-cost))` is supported",
                            "metric",
                        );
                    }
                }
                Some(other) => {
                    let other = other.to_string();
                    p.err(
                        *span,
                        format!("unknown problem section `{other}`"),
                        "expected :domain, :objects, :init, :goal or :metric",
                    );
                }
                None => p.err(*span, "expected a section like `(:init ...)`", "here"),
            }
        }
        if !saw_goal {
            p.err(def_span, "the problem has no `(:goal ...)`", "goal missing");
        }
        super::check::check_problem(src, &pr, &mut p.errors);
        Some(pr)
    })();
    match problem {
        Some(pr) if p.errors.is_empty() => Ok(pr),
        _ => Err(Diagnostics(p.errors)),
    }
}
