//! The objects, types and predicates of both models together.

use super::task::{GroundAtom, Symbols};
use crate::diag::{Diagnostic, Diagnostics, Source, did_you_mean};
use crate::pddl::{AtomExpr, Domain, Problem, Term, TypeRef};
use hashbrown::HashMap;
use std::collections::BTreeSet;
use std::sync::Arc;

/// Union of both models' objects (problem objects and domain constants), types and predicates.
#[derive(Debug, Clone)]
pub struct Universe {
    pub symbols: Symbols,
    predicate_ids: HashMap<String, u32>,
    pub arity: Vec<usize>,
    /// Parameter types of each predicate, as first declared.
    param_types: Vec<Vec<TypeRef>>,
    object_ids: HashMap<String, u32>,
    /// Type name to the objects that have it (subtypes included).
    type_objects: HashMap<String, Vec<u32>>,
}

impl Universe {
    pub fn predicate(&self, name: &str) -> Option<u32> {
        self.predicate_ids.get(name).copied()
    }
    /// Declare a predicate the grounder introduces (an auxiliary one: see
    /// [`super::axiomatize`]); its id.
    pub fn add_predicate(&mut self, name: &str, params: Vec<TypeRef>) -> u32 {
        if let Some(id) = self.predicate(name) {
            return id;
        }
        let id = self.symbols.predicates.len() as u32;
        self.predicate_ids.insert(name.to_string(), id);
        self.symbols.predicates.push(name.to_string());
        self.arity.push(params.len());
        self.param_types.push(params);
        id
    }
    pub fn object(&self, name: &str) -> Option<u32> {
        self.object_ids.get(name).copied()
    }
    pub fn num_objects(&self) -> usize {
        self.symbols.objects.len()
    }
    /// Objects of a type expression (`either` is a union). Unknown types have no objects.
    pub fn objects_of(&self, ty: &TypeRef) -> Vec<u32> {
        let mut set = BTreeSet::new();
        for t in &ty.alternatives {
            if let Some(objs) = self.type_objects.get(&t.name) {
                set.extend(objs.iter().copied());
            }
        }
        set.into_iter().collect()
    }

    /// Whether an object has one of the types of `ty`: a binary search per alternative, not
    /// a copy of the type's objects (an `:init` of many atoms over many objects stays fast).
    fn has_type(&self, o: u32, ty: &TypeRef) -> bool {
        ty.alternatives.iter().any(|t| {
            self.type_objects
                .get(&t.name)
                .is_some_and(|objs| objs.binary_search(&o).is_ok())
        })
    }

    pub fn build(models: [(&Domain, &Problem); 2]) -> Result<Universe, Diagnostics> {
        let mut errs = Diagnostics::default();
        // Types: parent links from both domains.
        let mut parents: HashMap<String, BTreeSet<String>> = HashMap::new();
        for (d, _) in models {
            for t in &d.types {
                let e = parents.entry(t.name.name.clone()).or_default();
                for p in &t.ty.alternatives {
                    if p.name != t.name.name {
                        e.insert(p.name.clone());
                    }
                }
            }
        }
        // Predicates.
        let mut predicate_ids = HashMap::new();
        let mut arity = Vec::new();
        let mut param_types: Vec<Vec<TypeRef>> = Vec::new();
        let mut predicates = Vec::new();
        let mut declared_at: HashMap<String, (Arc<Source>, crate::diag::Span)> = HashMap::new();
        for (d, _) in models {
            for p in &d.predicates {
                match predicate_ids.get(&p.name.name) {
                    Some(&id) => {
                        if arity[id as usize] != p.params.len() {
                            let (src, span) = &declared_at[&p.name.name];
                            errs.push(
                                Diagnostic::at(&d.source, p.span, format!("predicate `{}` is declared with {} argument(s) here and {} in the other domain", p.name.name, p.params.len(), arity[id as usize]))
                                    .label("arity differs")
                                    .note(src, *span, "first declared here"),
                            );
                        }
                    }
                    None => {
                        predicate_ids.insert(p.name.name.clone(), predicates.len() as u32);
                        arity.push(p.params.len());
                        param_types.push(p.params.iter().map(|t| t.ty.clone()).collect());
                        predicates.push(p.name.name.clone());
                        declared_at.insert(p.name.name.clone(), (d.source.clone(), p.span));
                    }
                }
            }
        }
        // Objects: constants of both domains and objects of both problems.
        let mut object_ids: HashMap<String, u32> = HashMap::new();
        let mut objects: Vec<String> = Vec::new();
        let mut object_types: Vec<BTreeSet<String>> = Vec::new();
        let mut object_decl: Vec<(Arc<Source>, crate::diag::Span, String)> = Vec::new();
        for (d, p) in models {
            for (src, list) in [(&d.source, &d.constants), (&p.source, &p.objects)] {
                for o in list {
                    let tys: BTreeSet<String> =
                        o.ty.alternatives.iter().map(|t| t.name.clone()).collect();
                    let shown = tys.iter().cloned().collect::<Vec<_>>().join(" or ");
                    match object_ids.get(&o.name.name) {
                        Some(&id) => {
                            let prev = &object_types[id as usize];
                            if *prev != tys {
                                let (psrc, pspan, pty) = &object_decl[id as usize];
                                errs.push(
                                    Diagnostic::at(src, o.name.span, format!("type clash: object `{}` is `{shown}` here and `{pty}` elsewhere", o.name.name))
                                        .label("declared with another type")
                                        .note(psrc, *pspan, "first declared here"),
                                );
                            }
                        }
                        None => {
                            object_ids.insert(o.name.name.clone(), objects.len() as u32);
                            objects.push(o.name.name.clone());
                            object_types.push(tys);
                            object_decl.push((src.clone(), o.name.span, shown));
                        }
                    }
                }
            }
        }
        let mut type_objects: HashMap<String, Vec<u32>> = HashMap::new();
        for (id, tys) in object_types.iter().enumerate() {
            let mut all = BTreeSet::new();
            let mut stack: Vec<String> = tys.iter().cloned().collect();
            while let Some(t) = stack.pop() {
                if all.insert(t.clone())
                    && let Some(ps) = parents.get(&t)
                {
                    stack.extend(ps.iter().cloned());
                }
            }
            all.insert("object".to_string());
            for t in all {
                type_objects.entry(t).or_default().push(id as u32);
            }
        }
        let u = Universe {
            symbols: Symbols {
                predicates,
                objects,
            },
            predicate_ids,
            arity,
            param_types,
            object_ids,
            type_objects,
        };
        // Names used in each problem must be known.
        for (d, p) in models {
            for a in &p.init {
                if let Err(e) = u.resolve_in(a, &p.source, Some(d)) {
                    errs.push(e);
                }
            }
        }
        if errs.is_empty() { Ok(u) } else { Err(errs) }
    }

    /// A ground atom written in a problem or manifest. With a domain, its predicates are the
    /// ones it must come from.
    pub fn resolve_in(
        &self,
        a: &AtomExpr,
        src: &Arc<Source>,
        domain: Option<&Domain>,
    ) -> Result<GroundAtom, Diagnostic> {
        let pname = &a.predicate.name;
        let known_here = domain.is_none_or(|d| d.predicates.iter().any(|p| &p.name.name == pname));
        let Some(pid) = self.predicate(pname).filter(|_| known_here) else {
            let candidates: Vec<&str> = match domain {
                Some(d) => d.predicates.iter().map(|p| p.name.name.as_str()).collect(),
                None => self.symbols.predicates.iter().map(String::as_str).collect(),
            };
            let msg = match did_you_mean(pname, candidates) {
                Some(m) => format!("unknown predicate `{pname}` (did you mean `{m}`?)"),
                None => format!("unknown predicate `{pname}`"),
            };
            return Err(Diagnostic::at(src, a.predicate.span, msg).label("no domain declares it"));
        };
        if self.arity[pid as usize] != a.args.len() {
            return Err(Diagnostic::at(
                src,
                a.span,
                format!(
                    "`{pname}` takes {} argument(s), found {}",
                    self.arity[pid as usize],
                    a.args.len()
                ),
            )
            .label("wrong number of arguments"));
        }
        let mut args = Vec::new();
        for t in &a.args {
            let n = match t {
                Term::Const(n) => n,
                Term::Var(n) => {
                    return Err(Diagnostic::at(
                        src,
                        n.span,
                        "expected an object, found a variable",
                    )
                    .label("ground atoms name objects"));
                }
            };
            match self.object(&n.name) {
                Some(o) => {
                    let ty = &self.param_types[pid as usize][args.len()];
                    if !self.has_type(o, ty) {
                        let want: Vec<&str> =
                            ty.alternatives.iter().map(|t| t.name.as_str()).collect();
                        return Err(Diagnostic::at(
                            src,
                            n.span,
                            format!(
                                "`{}` is not of type `{}`, which argument {} of `{pname}` needs",
                                n.name,
                                want.join(" or "),
                                args.len() + 1
                            ),
                        )
                        .label("wrong type"));
                    }
                    args.push(o)
                }
                None => {
                    let msg = match did_you_mean(
                        &n.name,
                        self.symbols.objects.iter().map(String::as_str),
                    ) {
                        Some(m) => format!("unknown object `{}` (did you mean `{m}`?)", n.name),
                        None => format!("unknown object `{}`", n.name),
                    };
                    return Err(Diagnostic::at(src, n.span, msg)
                        .label("not declared in either problem or domain"));
                }
            }
        }
        Ok(GroundAtom {
            predicate: pid,
            args,
        })
    }
}
