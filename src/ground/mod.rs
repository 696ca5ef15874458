//! Relaxed-reachability grounding of both models over one shared table of ground atoms.
//!
//! Starting from the union of both initial states and every atom a candidate modification
//! could add, the actions of both domains are instantiated until no new atom appears (the
//! delete relaxation, as Fast Downward's translator does). One grounding then serves every
//! design: a modification only changes initial states.

pub mod axiomatize;
mod effect;
mod formula;
mod join;
pub mod mutex;
mod raw;
pub mod task;
pub mod universe;

pub use task::*;
pub use universe::Universe;

use crate::diag::{Diagnostic, Diagnostics, Source};
use crate::limits::{LimitHit, MemoryLimit, human_bytes, live_bytes, thousands};
use crate::pddl::{Domain, Problem};
use effect::{EffLit, EffectCtx, ground_atom, ground_effect};
use formula::{Converter, LTerm, Lit, Scope, dnf};
use hashbrown::{HashMap, HashSet};
use join::{FactIndex, Trigger, Variant, bind, enumerate, fire, triggers};
use raw::RawAction;
use std::collections::VecDeque;
use std::sync::Arc;

/// Which model of the pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    Robot = 0,
    Human = 1,
}

impl Side {
    pub const BOTH: [Side; 2] = [Side::Robot, Side::Human];
    pub fn index(self) -> usize {
        self as usize
    }
    pub fn other(self) -> Side {
        match self {
            Side::Robot => Side::Human,
            Side::Human => Side::Robot,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Side::Robot => "robot",
            Side::Human => "human",
        }
    }
}

/// The grounded pair: shared table, one ground model per side.
#[derive(Clone, Debug)]
pub struct Grounding {
    pub universe: Universe,
    pub table: FluentTable,
    /// Indexed by [`Side::index`].
    pub models: [GroundModel; 2],
}

impl Grounding {
    pub fn model(&self, side: Side) -> &GroundModel {
        &self.models[side.index()]
    }
}

struct Schema<'a> {
    side: Side,
    variants: Vec<Variant>,
    action: &'a crate::pddl::Action,
    source: Arc<Source>,
    /// A `:derived` rule, grounded as an action that adds its head.
    axiom: bool,
}

/// A `:derived` rule as the action the grounder instantiates: its parameters, its body as
/// the precondition, its head as the one effect.
fn rule_action(r: &crate::pddl::Derived) -> crate::pddl::Action {
    use crate::pddl::{Action, AtomExpr, Effect, Term};
    Action {
        name: r.predicate.clone(),
        params: r.params.clone(),
        precondition: Some(r.body.clone()),
        effect: Some(Effect::Add(AtomExpr {
            predicate: r.predicate.clone(),
            args: r.params.iter().map(|p| Term::Var(p.name.clone())).collect(),
            span: r.span,
        })),
        span: r.span,
    }
}

fn lift_schemas<'a>(
    u: &Universe,
    side: Side,
    d: &Domain,
    actions: impl Iterator<Item = (&'a crate::pddl::Action, bool)>,
    errs: &mut Diagnostics,
) -> Vec<Schema<'a>> {
    let conv = Converter::new(u, d.source.clone());
    let mut out = Vec::new();
    for (a, axiom) in actions {
        let mut scope = Scope::new(&a.params, u, true);
        let disjuncts = match &a.precondition {
            None => Some(vec![Vec::new()]),
            Some(c) => match conv.convert(c, true, &mut scope) {
                Ok(f) => dnf(&f),
                Err(e) => {
                    errs.push(e);
                    continue;
                }
            },
        };
        let Some(disjuncts) = disjuncts else {
            errs.push(Diagnostic::at(&d.source, a.name.span, format!("the precondition of `{}` has more than {} cases in disjunctive normal form", a.name.name, formula::MAX_DISJUNCTS)).label("too many disjuncts"));
            continue;
        };
        let mut variants = Vec::new();
        for conj in disjuncts {
            let mut v = Variant {
                var_objects: scope.var_types.clone(),
                needed: (0..a.params.len()).collect(),
                pos: Vec::new(),
                neg: Vec::new(),
                eqs: Vec::new(),
            };
            let mut is_needed = vec![false; v.var_objects.len()];
            for &i in &v.needed {
                is_needed[i] = true;
            }
            for lit in conj {
                let terms: &[LTerm] = match &lit {
                    Lit::Atom(at, _) => &at.args,
                    Lit::Eq(a, b, _) => &[*a, *b],
                };
                for t in terms {
                    if let LTerm::Var(i) = *t
                        && !is_needed[i]
                    {
                        is_needed[i] = true;
                        v.needed.push(i);
                    }
                }
                match lit {
                    Lit::Atom(at, true) => v.pos.push(at),
                    Lit::Atom(at, false) => v.neg.push(at),
                    Lit::Eq(a, b, p) => v.eqs.push((a, b, p)),
                }
            }
            variants.push(v);
        }
        out.push(Schema {
            side,
            variants,
            action: a,
            source: d.source.clone(),
            axiom,
        });
    }
    out
}

/// Ground both models within the process's memory limit (`--max-memory`, else three
/// quarters of the machine's memory: [`MemoryLimit::process_default`]). `extra` are atoms
/// that a modification may add: they seed the reachability like initial atoms.
pub fn ground(
    universe: Universe,
    models: [(&Domain, &Problem); 2],
    extra: &[GroundAtom],
) -> Result<Grounding, Diagnostics> {
    ground_within(universe, models, extra, MemoryLimit::process_default())
}

/// How many new bindings or ground actions between two looks at the live heap.
const MEMORY_CHECK_EVERY: usize = 4096;

/// Run a join (`join` gets the output sink) keeping each binding in `into` and counting it in
/// `count`; every [`MEMORY_CHECK_EVERY`] bindings counted, a look at the live heap stops the
/// join once it is past `memory`. Whether it stopped so.
fn collect_within(
    memory: MemoryLimit,
    into: &mut Vec<Vec<Option<u32>>>,
    count: &mut usize,
    join: impl FnOnce(&mut dyn FnMut(&[Option<u32>]) -> bool),
) -> bool {
    let mut over = false;
    join(&mut |b| {
        into.push(b.to_vec());
        *count += 1;
        over = count.is_multiple_of(MEMORY_CHECK_EVERY) && !memory.allows(0);
        !over
    });
    over
}

/// The limit met while grounding (exit 3): the live heap, and how far grounding got.
fn memory_hit(memory: MemoryLimit, progress: String) -> Diagnostic {
    Diagnostic::limit(LimitHit {
        resource: "memory",
        reached: format!(
            "{} in use while grounding, {progress}",
            human_bytes(live_bytes() as u64),
        ),
        flag: format!("--max-memory (now {memory})"),
    })
}

fn actions_built(raw: &[Vec<RawAction>; 2]) -> String {
    format!(
        "after {} ground actions",
        thousands((raw[0].len() + raw[1].len()) as u64)
    )
}

/// [`ground`] with a memory limit: grounding stops with a resource-limit diagnostic (exit 3)
/// when the live heap passes `memory`.
pub fn ground_within(
    universe: Universe,
    models: [(&Domain, &Problem); 2],
    extra: &[GroundAtom],
    memory: MemoryLimit,
) -> Result<Grounding, Diagnostics> {
    ground_with(universe, models, extra, memory, false)
}

/// [`ground`] with every condition compiled by [`axiomatize`], not only those too large in
/// normal form: what the tests compare against the plain grounding.
pub fn ground_axiomatizing_all(
    universe: Universe,
    models: [(&Domain, &Problem); 2],
) -> Result<Grounding, Diagnostics> {
    ground_with(universe, models, &[], MemoryLimit::process_default(), true)
}

fn ground_with(
    universe: Universe,
    models: [(&Domain, &Problem); 2],
    extra: &[GroundAtom],
    memory: MemoryLimit,
    axiomatize_all: bool,
) -> Result<Grounding, Diagnostics> {
    let u = &universe;
    let mut errs = Diagnostics::default();
    let mut inits: [Vec<GroundAtom>; 2] = Default::default();
    for (i, (d, p)) in models.iter().enumerate() {
        for a in &p.init {
            match u.resolve_in(a, &p.source, Some(d)) {
                Ok(g) => inits[i].push(g),
                Err(e) => errs.push(e),
            }
        }
    }
    for (d, p) in &models {
        let derived: HashSet<&str> = d
            .derived
            .iter()
            .map(|r| r.predicate.name.as_str())
            .collect();
        for a in p
            .init
            .iter()
            .filter(|a| derived.contains(a.predicate.name.as_str()))
        {
            errs.push(
                Diagnostic::at(
                    &p.source,
                    a.span,
                    format!(
                        "the initial state sets `{}`, a derived predicate",
                        a.predicate.name
                    ),
                )
                .label("derived atoms follow from their rules"),
            );
        }
    }
    // Conditions too large in normal form get their universal quantifiers compiled to
    // auxiliary derived predicates ([`axiomatize`]).
    let mut universe = universe;
    let mut aux = axiomatize::AuxRules::default();
    let rewritten: [Option<Domain>; 2] =
        [0, 1].map(|i| axiomatize_domain(models[i].0, &mut universe, &mut aux, axiomatize_all));
    let u = &universe;
    let models: [(&Domain, &Problem); 2] =
        [0, 1].map(|i| (rewritten[i].as_ref().unwrap_or(models[i].0), models[i].1));
    let rules: [Vec<crate::pddl::Action>; 2] =
        models.map(|(d, _)| d.derived.iter().map(rule_action).collect());
    let mut schemas = Vec::new();
    for ((side, (d, _)), rules) in Side::BOTH.iter().zip(models.iter()).zip(&rules) {
        let actions = d
            .actions
            .iter()
            .map(|a| (a, false))
            .chain(rules.iter().map(|a| (a, true)));
        schemas.extend(lift_schemas(u, *side, d, actions, &mut errs));
    }
    // Goals, each in DNF over ground atoms.
    let mut goals: [Vec<Vec<(GroundAtom, bool)>>; 2] = Default::default();
    for (i, (_, p)) in models.iter().enumerate() {
        let conv = Converter::new(u, p.source.clone());
        let mut scope = Scope::new(&[], u, false);
        let Some(g) = &p.goal else { continue };
        match conv.convert(g, true, &mut scope).map(|f| dnf(&f)) {
            Ok(Some(ds)) => {
                for conj in ds {
                    let mut c = Vec::new();
                    let mut ok = true;
                    for lit in conj {
                        match lit {
                            Lit::Atom(a, pos) => c.push((ground_atom(&a, &[]), pos)),
                            Lit::Eq(x, y, pos) => ok &= (bind(x, &[]) == bind(y, &[])) == pos,
                        }
                    }
                    if ok {
                        c.sort();
                        c.dedup();
                        goals[i].push(c);
                    }
                }
                goals[i].sort();
                goals[i].dedup();
            }
            Ok(None) => errs.push(Diagnostic::at(
                &p.source,
                p.goal_span,
                "the goal has too many cases in disjunctive normal form",
            )),
            Err(e) => errs.push(e),
        }
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    if goals[0] != goals[1] {
        return Err(goal_mismatch(u, &goals, models).into());
    }

    let cost_values: [HashMap<(String, Vec<u32>), i64>; 2] = [0, 1].map(|i| {
        let p = models[i].1;
        p.init_functions
            .iter()
            .filter_map(|f| {
                let args: Option<Vec<u32>> = f
                    .function
                    .args
                    .iter()
                    .map(|t| u.object(&t.name().name))
                    .collect();
                Some(((f.function.predicate.name.clone(), args?), f.value))
            })
            .collect()
    });
    let nobj = u.num_objects();
    let convs: Vec<Converter> = schemas
        .iter()
        .map(|s| Converter::new(u, s.source.clone()))
        .collect();
    let ctxs: Vec<EffectCtx> = schemas
        .iter()
        .zip(&convs)
        .map(|(s, conv)| {
            let side = s.side.index();
            EffectCtx {
                conv,
                cost_values: &cost_values[side],
                use_costs: models[side].1.metric_minimize_total_cost,
                memory,
            }
        })
        .collect();

    // Fixpoint of the delete relaxation.
    let mut facts = FactIndex::default();
    let reached = match reach(
        &schemas,
        &ctxs,
        u,
        inits.iter().flatten().chain(extra),
        &mut facts,
        nobj,
        memory,
    ) {
        Ok(r) => r,
        Err(d) => {
            errs.push(d);
            return Err(errs);
        }
    };
    // Every action over the reached atoms, in the order of a scan of each predicate's facts
    // in the order reached.
    let mut raw: [Vec<RawAction>; 2] = Default::default();
    for (s, cx) in schemas.iter().zip(&ctxs) {
        let side = s.side.index();
        for v in &s.variants {
            let mut bindings: Vec<Vec<Option<u32>>> = Vec::new();
            let mut count = 0;
            let over = collect_within(memory, &mut bindings, &mut count, |out| {
                enumerate(v, &mut facts, nobj, out)
            });
            if over {
                errs.push(memory_hit(memory, actions_built(&raw)));
                return Err(errs);
            }
            for b in bindings {
                let (effs, cost) = match instantiate(s, cx, u, &b) {
                    Ok(r) => r,
                    Err(d) => {
                        errs.push(d);
                        return Err(errs);
                    }
                };
                let mut name = format!("({}", s.action.name.name);
                for o in b.iter().take(s.action.params.len()) {
                    name.push(' ');
                    name.push_str(&u.symbols.objects[o.unwrap_or(0) as usize]);
                }
                name.push(')');
                let pre_pos = v.pos.iter().map(|a| ground_atom(a, &b)).collect();
                let pre_neg = v.neg.iter().map(|a| ground_atom(a, &b)).collect();
                if raw[side].len().is_multiple_of(MEMORY_CHECK_EVERY) && !memory.allows(0) {
                    errs.push(memory_hit(memory, actions_built(&raw)));
                    return Err(errs);
                }
                raw[side].push(RawAction {
                    name,
                    cost,
                    pre_pos,
                    pre_neg,
                    effs,
                    axiom: s.axiom,
                });
            }
        }
    }
    // The table: every reached atom and every goal atom.
    let mut all: Vec<GroundAtom> = reached.iter().cloned().collect();
    all.extend(goals.iter().flatten().flatten().map(|g| g.0.clone()));
    let changed_atoms: HashSet<&GroundAtom> = raw
        .iter()
        .flatten()
        .flat_map(|a| a.effs.iter())
        .filter(|e| reached.contains(&e.atom))
        .map(|e| &e.atom)
        .collect();
    let table = FluentTable::new(&u.symbols, all, |a| changed_atoms.contains(a));
    // It borrows `raw`, which the loop below takes apart.
    drop(changed_atoms);
    let id = |a: &GroundAtom| {
        table
            .id(a)
            .expect("every atom of an action is in the table")
    };
    let mut models_out: [GroundModel; 2] = Default::default();
    for side in 0..2 {
        let mut seen = HashSet::new();
        let mut acts = Vec::new();
        let mut axioms = Vec::new();
        for r in std::mem::take(&mut raw[side]) {
            let axiom = r.axiom;
            let Some(a) = r.into_action(&reached, &id) else {
                continue;
            };
            if axiom {
                if let Some(&head) = a.add.first() {
                    axioms.push(GroundAxiom {
                        head,
                        pos: a.pre_pos,
                        neg: a.pre_neg,
                        stratum: 0,
                    });
                }
            } else if seen.insert(a.clone()) {
                acts.push(a);
            }
        }
        acts.sort_by(|a, b| a.name.cmp(&b.name));
        axioms.sort_by(|a, b| (a.head, &a.pos, &a.neg).cmp(&(b.head, &b.pos, &b.neg)));
        axioms.dedup();
        if let Err(d) = stratify(&mut axioms, &table, models[side].0) {
            errs.push(d);
            return Err(errs);
        }
        let mut init: Vec<AtomId> = inits[side].iter().map(&id).collect();
        init.sort_unstable();
        init.dedup();
        let goal = Goal {
            disjuncts: goals[side]
                .iter()
                .map(|c| {
                    let pos = c.iter().filter(|l| l.1).map(|l| id(&l.0)).collect();
                    let neg = c.iter().filter(|l| !l.1).map(|l| id(&l.0)).collect();
                    (pos, neg)
                })
                .collect(),
        };
        let (d, p) = models[side];
        models_out[side] = GroundModel {
            init,
            actions: acts,
            axioms,
            goal,
            objects: d.constants.len() + p.objects.len(),
            uses_costs: p.metric_minimize_total_cost,
        };
    }
    Ok(Grounding {
        universe,
        table,
        models: models_out,
    })
}

/// A schema's effect under one binding of its variables, and its cost.
fn instantiate(
    s: &Schema,
    cx: &EffectCtx,
    u: &Universe,
    b: &[Option<u32>],
) -> Result<(Vec<EffLit>, u64), Diagnostic> {
    let mut scope = Scope::new(&[], u, false);
    for (i, p) in s.action.params.iter().enumerate() {
        scope.names.push((
            p.name.name.clone(),
            LTerm::Obj(b.get(i).copied().flatten().unwrap_or(0)),
        ));
    }
    let mut effs = Vec::new();
    let mut cost = if cx.use_costs { 0 } else { 1 };
    if let Some(e) = &s.action.effect {
        ground_effect(cx, e, &mut scope, &[], &mut effs, &mut cost)?;
    }
    Ok((effs, cost))
}

/// A variant with more distinct positive atoms than this, or more variables, is not joined
/// incrementally (one trigger per atom) but joined whole again whenever one of its
/// predicates has new facts.
const MAX_TRIGGER_ATOMS: usize = 32;
const MAX_TRIGGER_VARS: usize = 64;

/// The reached atoms and the work still waiting on them.
#[derive(Default)]
struct Reach {
    reached: HashSet<GroundAtom>,
    /// Reached, not yet joined against the rules (first in, first out).
    queue: VecDeque<GroundAtom>,
    /// Add effects waiting on an unreached atom of their condition: the atom added, and the
    /// condition's positive atoms.
    pending: HashMap<GroundAtom, Vec<(GroundAtom, Vec<GroundAtom>)>>,
    /// Bindings found, for the memory checks.
    bindings: usize,
}

impl Reach {
    fn add(&mut self, a: GroundAtom) {
        if !self.reached.contains(&a) {
            self.reached.insert(a.clone());
            self.queue.push_back(a);
        }
    }

    /// An add effect whose condition's positive atoms `cond` all hold adds its atom now;
    /// otherwise it waits on the first that does not hold yet.
    fn add_when(&mut self, atom: GroundAtom, cond: Vec<GroundAtom>) {
        if self.reached.contains(&atom) {
            return;
        }
        match cond.iter().find(|c| !self.reached.contains(*c)) {
            None => self.add(atom),
            Some(c) => {
                let c = c.clone();
                self.pending.entry(c).or_default().push((atom, cond));
            }
        }
    }

    fn effects(&mut self, effs: Vec<EffLit>) {
        for e in effs {
            if e.add {
                let cond = e.cond.into_iter().filter(|l| l.1).map(|l| l.0).collect();
                self.add_when(e.atom, cond);
            }
        }
    }
}

/// The least set of atoms closed under the relaxed actions, as Fast Downward's translator
/// computes it: a queue of newly reached atoms, each joined only against the rules whose
/// atoms it can match, with the atoms taken from the queue so far indexed by predicate and
/// bound arguments. On return every reached atom is in `facts`, in the order reached.
fn reach<'g>(
    schemas: &[Schema],
    ctxs: &[EffectCtx],
    u: &Universe,
    seeds: impl Iterator<Item = &'g GroundAtom>,
    facts: &mut FactIndex,
    nobj: usize,
    memory: MemoryLimit,
) -> Result<HashSet<GroundAtom>, Diagnostic> {
    struct Rule {
        schema: usize,
        variant: usize,
        trigger: Trigger,
    }
    let mut r = Reach::default();
    for a in seeds {
        r.add(a.clone());
    }
    let progress = |r: &Reach| {
        format!(
            "after {} bindings ({} atoms reached)",
            thousands(r.bindings as u64),
            thousands(r.reached.len() as u64)
        )
    };
    // Rules by the predicate of their trigger atom; the variants joined whole.
    let mut rules: Vec<Rule> = Vec::new();
    let mut by_predicate: HashMap<u32, Vec<usize>> = HashMap::new();
    let mut allowed: HashMap<(usize, usize), Vec<Vec<bool>>> = HashMap::new();
    let mut whole: Vec<(usize, usize, Option<Vec<usize>>)> = Vec::new();
    for (si, s) in schemas.iter().enumerate() {
        for (vi, v) in s.variants.iter().enumerate() {
            let distinct: HashSet<_> = v.pos.iter().collect();
            if v.pos.is_empty()
                || distinct.len() > MAX_TRIGGER_ATOMS
                || v.var_objects.len() > MAX_TRIGGER_VARS
            {
                whole.push((si, vi, None));
                continue;
            }
            allowed.insert((si, vi), join::allowed(v, nobj));
            for t in triggers(v, facts) {
                by_predicate
                    .entry(v.pos[t.atom].predicate)
                    .or_default()
                    .push(rules.len());
                rules.push(Rule {
                    schema: si,
                    variant: vi,
                    trigger: t,
                });
            }
        }
    }
    let mut bindings: Vec<Vec<Option<u32>>> = Vec::new();
    loop {
        while let Some(a) = r.queue.pop_front() {
            facts.push(a.predicate, a.args.clone());
            if let Some(waiting) = r.pending.remove(&a) {
                for (atom, cond) in waiting {
                    r.add_when(atom, cond);
                }
            }
            for &ri in by_predicate.get(&a.predicate).into_iter().flatten() {
                let rule = &rules[ri];
                let s = &schemas[rule.schema];
                let v = &s.variants[rule.variant];
                let Some(allowed) = allowed.get(&(rule.schema, rule.variant)) else {
                    continue;
                };
                let over = collect_within(memory, &mut bindings, &mut r.bindings, |out| {
                    fire(v, &rule.trigger, &a.args, facts, allowed, out)
                });
                if over {
                    return Err(memory_hit(memory, progress(&r)));
                }
                for b in bindings.drain(..) {
                    r.effects(instantiate(s, &ctxs[rule.schema], u, &b)?.0);
                }
            }
        }
        // The variants joined whole, against every atom reached: again only when one of
        // their predicates has new facts.
        for (si, vi, seen) in &mut whole {
            let s = &schemas[*si];
            let v = &s.variants[*vi];
            let lens: Vec<usize> = v.pos.iter().map(|a| facts.len(a.predicate)).collect();
            if seen.as_ref() == Some(&lens) {
                continue;
            }
            *seen = Some(lens);
            let over = collect_within(memory, &mut bindings, &mut r.bindings, |out| {
                enumerate(v, facts, nobj, out)
            });
            if over {
                return Err(memory_hit(memory, progress(&r)));
            }
            for b in bindings.drain(..) {
                r.effects(instantiate(s, &ctxs[*si], u, &b)?.0);
            }
        }
        if r.queue.is_empty() {
            return Ok(r.reached);
        }
    }
}

fn goal_mismatch(
    u: &Universe,
    goals: &[Vec<Vec<(GroundAtom, bool)>>; 2],
    models: [(&Domain, &Problem); 2],
) -> Diagnostic {
    let lits = |g: &Vec<Vec<(GroundAtom, bool)>>| -> HashSet<(GroundAtom, bool)> {
        g.iter().flatten().cloned().collect()
    };
    let (r, h) = (lits(&goals[0]), lits(&goals[1]));
    let show = |s: &HashSet<(GroundAtom, bool)>, o: &HashSet<(GroundAtom, bool)>| -> String {
        let mut v: Vec<String> = s
            .difference(o)
            .map(|(a, p)| {
                if *p {
                    u.symbols.atom_name(a)
                } else {
                    format!("(not {})", u.symbols.atom_name(a))
                }
            })
            .collect();
        v.sort();
        if v.is_empty() {
            "nothing".into()
        } else {
            v.join(" ")
        }
    };
    let (rp, hp) = (models[0].1, models[1].1);
    Diagnostic::at(
        &hp.source,
        hp.goal_span,
        "the human's goal differs from the robot's (the goal is the one the human gave: G^H = G^R)",
    )
    .label("this goal")
    .note(&rp.source, rp.goal_span, "the robot's goal")
    .help(format!(
        "only the robot's goal has {}; only the human's goal has {}",
        show(&r, &h),
        show(&h, &r)
    ))
}

/// Give each ground axiom its stratum: a derived predicate is evaluated after every derived
/// predicate its rules use negated (strictly lower stratum) and no earlier than those they use
/// positively. A cycle through a negation has no stratification: refused, as Fast Downward's
/// translator refuses it.
fn stratify(axioms: &mut [GroundAxiom], table: &FluentTable, d: &Domain) -> Result<(), Diagnostic> {
    let pred = |a: AtomId| table.atoms[a as usize].predicate;
    let derived: HashSet<u32> = axioms.iter().map(|x| pred(x.head)).collect();
    let mut stratum: HashMap<u32, usize> = derived.iter().map(|&p| (p, 0)).collect();
    let rounds = derived.len() + 1;
    for round in 0..=rounds {
        let mut changed = false;
        for x in axioms.iter() {
            let h = pred(x.head);
            let mut need = stratum[&h];
            for &a in &x.pos {
                if let Some(&s) = stratum.get(&pred(a)) {
                    need = need.max(s);
                }
            }
            for &a in &x.neg {
                if let Some(&s) = stratum.get(&pred(a)) {
                    need = need.max(s + 1);
                }
            }
            if need > stratum[&h] {
                stratum.insert(h, need);
                changed = true;
            }
        }
        if !changed {
            break;
        }
        if round == rounds {
            let span = d.derived.first().map_or(d.name.span, |r| r.span);
            return Err(Diagnostic::at(
                &d.source,
                span,
                "the derived predicates depend on each other through a negation: they cannot be stratified",
            )
            .label("a rule's body negates a predicate that depends on its head"));
        }
    }
    for x in axioms.iter_mut() {
        x.stratum = stratum[&pred(x.head)] as u32;
    }
    Ok(())
}

/// `d` with each precondition and rule body whose normal form has too many cases rewritten
/// by [`axiomatize::rewrite`], and the auxiliary rules added; `None` if nothing needed it.
/// The auxiliary predicates are declared in `u`.
fn axiomatize_domain(
    d: &Domain,
    u: &mut Universe,
    aux: &mut axiomatize::AuxRules,
    all: bool,
) -> Option<Domain> {
    let too_large = |u: &Universe, params: &[crate::pddl::Typed], c: &crate::pddl::Condition| {
        if all {
            return true;
        }
        let conv = Converter::new(u, d.source.clone());
        let mut scope = Scope::new(params, u, true);
        matches!(conv.convert(c, true, &mut scope).map(|f| dnf(&f)), Ok(None))
    };
    let first_rule = aux.rules.len();
    let mut out = d.clone();
    let mut changed = false;
    for a in &mut out.actions {
        if let Some(c) = &a.precondition
            && too_large(u, &a.params, c)
        {
            let mut scope = a.params.clone();
            a.precondition = Some(axiomatize::rewrite(c, true, &mut scope, aux));
            changed = true;
        }
    }
    for a in &mut out.actions {
        if let Some(e) = &mut a.effect {
            let mut scope = a.params.clone();
            changed |= axiomatize_effect(e, &mut scope, u, aux, &too_large);
        }
    }
    for r in &mut out.derived {
        if too_large(u, &r.params, &r.body) {
            let mut scope = r.params.clone();
            r.body = axiomatize::rewrite(&r.body, true, &mut scope, aux);
            changed = true;
        }
    }
    if !changed {
        return None;
    }
    for p in &aux.predicates[first_rule..] {
        u.add_predicate(
            &p.name.name,
            p.params.iter().map(|t| t.ty.clone()).collect(),
        );
    }
    out.derived.extend(aux.rules[first_rule..].iter().cloned());
    Some(out)
}

/// The `when` conditions of `e` too large in normal form, rewritten; whether any was.
fn axiomatize_effect(
    e: &mut crate::pddl::Effect,
    scope: &mut Vec<crate::pddl::Typed>,
    u: &Universe,
    aux: &mut axiomatize::AuxRules,
    too_large: &dyn Fn(&Universe, &[crate::pddl::Typed], &crate::pddl::Condition) -> bool,
) -> bool {
    use crate::pddl::Effect;
    match e {
        Effect::And(es, _) => {
            let mut any = false;
            for e in es {
                any |= axiomatize_effect(e, scope, u, aux, too_large);
            }
            any
        }
        Effect::Forall(vars, body, _) => {
            let n = scope.len();
            scope.extend(vars.iter().cloned());
            let any = axiomatize_effect(body, scope, u, aux, too_large);
            scope.truncate(n);
            any
        }
        Effect::When(c, body, _) => {
            let mut any = axiomatize_effect(body, scope, u, aux, too_large);
            if too_large(u, scope, c) {
                *c = axiomatize::rewrite(c, true, &mut scope.clone(), aux);
                any = true;
            }
            any
        }
        Effect::Add(_) | Effect::Delete(_) | Effect::IncreaseCost(..) => false,
    }
}
