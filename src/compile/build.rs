//! The compiled tasks of SPEC §4, built from a grounded pair as an [`ir::Task`].
//!
//! Fluents: for every atom `f` of the table F, a robot copy `(r-f ...)`, a human copy
//! `(h-f ...)` and a compare fluent `(k-f ...)` (κ in the paper), all over domain constants;
//! housekeeping fluents are 0-ary with underscores (`robot_can_act`), so they never collide
//! with a copy (a copy's name has `-` as its second character).

use super::ir::{self, Action, Block, Group, Lit, Task, When, ident};
use super::{Bound, Costs, Kind};

mod design;
use crate::ground::{AtomId, Side};
use crate::pair::{Design, Pair};
pub(super) use design::first_steps;

/// What to build; checked by the caller (conjunctive goal, costs that fit, ids in range).
pub(super) struct Job<'a> {
    pub pair: &'a Pair,
    pub kind: Kind,
    /// The design applied to both initial states (bound tasks only).
    pub design: &'a Design,
    /// Designs the design task must not find again.
    pub excluded: &'a [Design],
    pub flat: bool,
    pub costs: Costs,
    /// Cost of one counted check.
    pub check_cost: u64,
}

/// The built task, and which action chooses which modification.
pub(super) struct Built {
    pub task: Task,
    pub design_actions: Vec<(String, u32)>,
}

/// The task's atoms, numbered: the robot's, the human's and the compare copy of every atom
/// of F (`0..n`, `n..2n`, `2n..3n`, in the table's order), the four flags, then the design
/// task's budget steps (`budget_t`, `spent_t` in turn) and one `chosen_m` per modification.
/// Fixed positions, so that a literal costs no lookup.
struct Fluents {
    n: u32,
    steps: u32,
}

impl Fluents {
    const FLAGS: [&str; 4] = [
        "(robot_can_act)",
        "(human_can_act)",
        "(design_allowed)",
        "(unseen_design)",
    ];

    fn copy(&self, side: Side) -> u32 {
        match side {
            Side::Robot => 0,
            Side::Human => self.n,
        }
    }
    fn r(&self, a: usize) -> u32 {
        a as u32
    }
    fn h(&self, a: usize) -> u32 {
        self.n + a as u32
    }
    fn k(&self, a: usize) -> u32 {
        2 * self.n + a as u32
    }
    /// The flag at index `i` of [`Fluents::FLAGS`].
    fn flag(&self, i: usize) -> u32 {
        3 * self.n + i as u32
    }
    fn robot_can_act(&self) -> u32 {
        self.flag(0)
    }
    fn human_can_act(&self) -> u32 {
        self.flag(1)
    }
    fn can_act(&self, side: Side) -> u32 {
        match side {
            Side::Robot => self.robot_can_act(),
            Side::Human => self.human_can_act(),
        }
    }
    fn design_allowed(&self) -> u32 {
        self.flag(2)
    }
    fn unseen(&self) -> u32 {
        self.flag(3)
    }
    fn budget(&self, t: u64) -> u32 {
        self.flag(Self::FLAGS.len()) + 2 * (t as u32 - 1)
    }
    fn spent(&self, t: u64) -> u32 {
        self.budget(t) + 1
    }
    fn chosen(&self, m: usize) -> u32 {
        self.flag(Self::FLAGS.len()) + 2 * self.steps + m as u32
    }

    /// The atoms' names, as [`ir::Task::atoms`] holds them.
    fn names(&self, pair: &Pair) -> Vec<String> {
        let table = &pair.grounding.table;
        let mut out = Vec::with_capacity(self.chosen(pair.modifications.len()) as usize);
        for prefix in ["r", "h", "k"] {
            // `(on a b)` becomes `(r-on a b)`.
            let copy = |n: &String| format!("({prefix}-{}", n.strip_prefix('(').unwrap_or(n));
            out.extend(table.names.iter().map(copy));
        }
        out.extend(Self::FLAGS.iter().map(|f| f.to_string()));
        for t in 1..=u64::from(self.steps) {
            out.push(budget(t));
            out.push(spent(t));
        }
        out.extend((0..pair.modifications.len()).map(chosen));
        out
    }
}

/// The literals of `atoms` in the copy that starts at `copy`.
fn lits(copy: u32, atoms: &[AtomId], pos: bool) -> impl Iterator<Item = Lit> + '_ {
    atoms.iter().map(move |&a| Lit {
        atom: copy + a,
        pos,
    })
}

fn budget(t: u64) -> String {
    format!("(budget_{t})")
}
fn spent(t: u64) -> String {
    format!("(spent_{t})")
}
fn chosen(m: usize) -> String {
    format!("(chosen_{m})")
}

struct Builder<'a> {
    job: &'a Job<'a>,
    f: Fluents,
    model_cost: u64,
}

pub(super) fn build(job: &Job) -> Built {
    let b = Builder {
        job,
        f: Fluents {
            n: job.pair.grounding.table.len() as u32,
            // The caller keeps a budget within MAX_DESIGN_ACTIONS.
            steps: match job.kind {
                Kind::Design { budget } => budget.unwrap_or(0) as u32,
                Kind::Bound(_) => 0,
            },
        },
        model_cost: match job.costs {
            Costs::Exact => 0,
            Costs::Paper => 1,
        },
    };
    let design_block = b.design_block();
    let design_actions = design_block
        .as_ref()
        .map(|(blk, ids)| {
            blk.actions
                .iter()
                .zip(ids)
                .map(|(a, &m)| (a.name.clone(), m))
                .collect()
        })
        .unwrap_or_default();
    let mut blocks = Vec::new();
    if let Some((blk, _)) = design_block {
        blocks.push(blk);
        blocks.push(b.design_completed());
    }
    blocks.push(b.model_block(Side::Human));
    blocks.push(b.model_block(Side::Robot));
    blocks.push(b.flips());
    blocks.push(b.checks());
    let names = b.names();
    let task = Task {
        header: b.header(),
        domain_name: names.0,
        problem_name: names.1,
        constants: job.pair.grounding.universe.symbols.objects.clone(),
        predicates: b.predicates(),
        atoms: b.f.names(job.pair),
        blocks,
        init: b.init(),
        goal: b.goal(),
    };
    Built {
        task,
        design_actions,
    }
}

impl Builder<'_> {
    fn is_design(&self) -> bool {
        matches!(self.job.kind, Kind::Design { .. })
    }
    /// The budget's steps: none in a priced design task, whose design actions carry the costs.
    fn budget(&self) -> u64 {
        u64::from(self.f.steps)
    }

    fn names(&self) -> (String, String) {
        let kind = match self.job.kind {
            Kind::Bound(Bound::Lower) => "lower",
            Kind::Bound(Bound::Upper) => "upper",
            Kind::Design { .. } => "design",
        };
        let fl = if self.job.flat { "-fl" } else { "" };
        let domain = format!("gsd-{kind}{fl}");
        let problem = format!("{}-{kind}{fl}", ident(&self.job.pair.name));
        (domain, problem)
    }

    fn header(&self) -> Vec<String> {
        let j = self.job;
        let n = j.pair.grounding.table.len();
        let form = if j.flat {
            "flattened (human and robot actions interleave; checks only after both stop)"
        } else {
            "ordered (the human's phase, then the robot's)"
        };
        let mut h = vec![format!(
            "gsd: the goal-state-divergence compilation of SPEC 4 for pair `{}`, {form}.",
            j.pair.name
        )];
        let designed = if j.design.is_empty() {
            "none".to_string()
        } else {
            j.pair.design_names(j.design).join(", ")
        };
        let p = j.check_cost;
        let model = match j.costs {
            Costs::Exact => "model actions cost 0",
            Costs::Paper => "model actions cost 1 (the paper's costs)",
        };
        match j.kind {
            Kind::Bound(Bound::Lower) => {
                h.push(format!(
                    "M^lambda for the lower bound MnGD; design applied: {designed}."
                ));
                h.push(format!(
                    "{model}, a disagreement check costs {p}, an agreement check 0."
                ));
                h.push(match j.costs {
                    Costs::Exact => "MnGD = the optimal plan cost.".to_string(),
                    Costs::Paper => format!("MnGD = floor(optimal plan cost / {p})."),
                });
            }
            Kind::Bound(Bound::Upper) => {
                h.push(format!(
                    "M^lambda for the upper bound MxGD; design applied: {designed}."
                ));
                h.push(format!(
                    "{model}, an agreement check costs {p}, a disagreement check 0."
                ));
                h.push(match j.costs {
                    Costs::Exact => format!("MxGD = {n} - the optimal plan cost."),
                    Costs::Paper => format!("MxGD = {n} - floor(optimal plan cost / {p})."),
                });
            }
            Kind::Design { budget: None } => {
                h.push(
                    "M^lambda_U, priced: each design action costs its modification's cost (no budget), then the two models; agreement checks only, at cost 0.".into(),
                );
                h.push(format!(
                    "The optimal cost is the least cost of a design, other than the {} excluded, that gives MnGD = 0; its design actions name the design.",
                    j.excluded.len()
                ));
            }
            Kind::Design {
                budget: Some(budget),
            } => {
                h.push(format!(
                    "M^lambda_U, the design compilation: modifications costing exactly {budget} in total, then the two models; agreement checks only."
                ));
                h.push(format!(
                    "A plan exists iff some design of cost {budget}, other than the {} excluded, gives MnGD = 0; its design actions name the design.",
                    j.excluded.len()
                ));
            }
        }
        h.push(format!(
            "|F| = {n}: every ground atom of both models (static atoms included) is compared."
        ));
        h
    }

    fn predicates(&self) -> Vec<Group<String>> {
        let g = &self.job.pair.grounding;
        let sym = &g.universe.symbols;
        let mut preds: Vec<u32> = Vec::new();
        for a in &g.table.atoms {
            if !preds.contains(&a.predicate) {
                preds.push(a.predicate);
            }
        }
        let decl = |prefix: &str| -> Vec<String> {
            preds
                .iter()
                .map(|&p| {
                    let mut s = format!("({prefix}-{}", sym.predicates[p as usize]);
                    for i in 0..g.universe.arity[p as usize] {
                        s.push_str(&format!(" ?x{}", i + 1));
                    }
                    s.push(')');
                    s
                })
                .collect()
        };
        let mut out = vec![
            Group {
                title: "F^R: the robot's copy of every atom of F.".into(),
                items: decl("r"),
            },
            Group {
                title: "F^H: the human's copy.".into(),
                items: decl("h"),
            },
            Group {
                title: "F^kappa: the atom has been compared.".into(),
                items: decl("k"),
            },
            Group {
                title: "Phases: which model may act.".into(),
                items: Fluents::FLAGS[..2].iter().map(|f| f.to_string()).collect(),
            },
        ];
        if self.is_design() {
            let mut items: Vec<String> =
                Fluents::FLAGS[2..].iter().map(|f| f.to_string()).collect();
            for t in 1..=self.budget() {
                items.push(budget(t));
                items.push(spent(t));
            }
            for (m, md) in self.job.pair.modifications.iter().enumerate() {
                items.push(format!("{} ; {}", chosen(m), ir::comment(&md.name)));
            }
            out.push(Group {
                title: "Design: the phase, the unseen-design guard, budget steps F^tau (left) and F^tau+ (spent), one fluent per modification F^D (chosen).".into(),
                items,
            });
        }
        out
    }

    /// The ground actions of one model over its copy, guarded by its can-act fluent.
    fn model_block(&self, side: Side) -> Block {
        let copy = self.f.copy(side);
        let can = self.f.can_act(side);
        let prefix = match side {
            Side::Robot => "r",
            Side::Human => "h",
        };
        let model = self.job.pair.grounding.model(side);
        let actions = model
            .actions
            .iter()
            .enumerate()
            .map(|(j, a)| {
                let mut pre = vec![Lit::pos(can)];
                pre.extend(lits(copy, &a.pre_pos, true));
                pre.extend(lits(copy, &a.pre_neg, false));
                let mut eff: Vec<Lit> = lits(copy, &a.add, true).collect();
                eff.extend(lits(copy, &a.del, false));
                let mut when = Vec::new();
                for c in &a.cond {
                    let mut e: Vec<Lit> = lits(copy, &c.add, true).collect();
                    e.extend(lits(copy, &c.del, false));
                    if c.pos.is_empty() && c.neg.is_empty() {
                        eff.extend(e);
                    } else {
                        let mut cond: Vec<Lit> = lits(copy, &c.pos, true).collect();
                        cond.extend(lits(copy, &c.neg, false));
                        when.push(When { cond, eff: e });
                    }
                }
                Action {
                    name: format!("{prefix}{j}-{}", ident(&a.name)),
                    note: format!("{} {}", side.name(), a.name),
                    pre,
                    eff,
                    when,
                    cost: self.model_cost,
                }
            })
            .collect();
        Block {
            title: format!(
                "The {}'s ground actions over F^{}, enabled by {}; cost {} each.",
                side.name(),
                if side == Side::Robot { "R" } else { "H" },
                Fluents::FLAGS[side as usize].trim_matches(['(', ')']),
                self.model_cost
            ),
            actions,
        }
    }

    /// `flip_H` and `flip_R`: a model stops, in a goal state.
    fn flips(&self) -> Block {
        let (gp, gn) = &self.job.pair.grounding.model(Side::Robot).goal.disjuncts[0];
        let goal = |side: Side| -> Vec<Lit> {
            let copy = self.f.copy(side);
            lits(copy, gp, true).chain(lits(copy, gn, false)).collect()
        };
        let (robot, human) = (self.f.robot_can_act(), self.f.human_can_act());
        let mut pre_h = vec![Lit::pos(human)];
        pre_h.extend(goal(Side::Human));
        let mut eff_h = vec![Lit::neg(human)];
        if !self.job.flat {
            eff_h.push(Lit::pos(robot));
        }
        let mut pre_r = vec![Lit::pos(robot)];
        pre_r.extend(goal(Side::Robot));
        let actions = vec![
            Action {
                name: "flip_h".into(),
                note: if self.job.flat {
                    "the human's model stops in a goal state".into()
                } else {
                    "the human's model stops in a goal state; the robot's phase begins".into()
                },
                pre: pre_h,
                eff: eff_h,
                when: Vec::new(),
                cost: 0,
            },
            Action {
                name: "flip_r".into(),
                note: "the robot's model stops in a goal state".into(),
                pre: pre_r,
                eff: vec![Lit::neg(robot)],
                when: Vec::new(),
                cost: 0,
            },
        ];
        Block {
            title: "Flips, cost 0: a model may stop once its copy satisfies the goal.".into(),
            actions,
        }
    }

    /// The compare actions, chained: atom i is compared only after atom i - 1 (SPEC 4.1,
    /// pitfall 1), and only once both models have stopped.
    fn checks(&self) -> Block {
        let (agree_cost, differ_cost) = match self.job.kind {
            Kind::Bound(Bound::Lower) => (0, self.job.check_cost),
            Kind::Bound(Bound::Upper) => (self.job.check_cost, 0),
            // A design task with a check cost counts disagreements (the inner step of
            // `Main` for l > 0); without one the disagreement checks are removed (l = 0).
            Kind::Design { .. } => (0, self.job.check_cost),
        };
        let names = &self.job.pair.grounding.table.names;
        let mut actions = Vec::new();
        for (i, name) in names.iter().enumerate() {
            let (r, h, k) = (self.f.r(i), self.f.h(i), self.f.k(i));
            let mut common = vec![
                Lit::neg(self.f.robot_can_act()),
                Lit::neg(self.f.human_can_act()),
                Lit::neg(k),
            ];
            if i > 0 {
                common.push(Lit::pos(self.f.k(i - 1)));
            } else if self.is_design() {
                // Neither model can act before the design phase ends either: without this
                // guard (absent from the paper's formulation) the checks could compare the
                // undesigned initial states.
                common.push(Lit::neg(self.f.design_allowed()));
            }
            let mut kinds = vec![
                ("agree-true", "true in both", true, true, agree_cost),
                ("agree-false", "false in both", false, false, agree_cost),
            ];
            if !self.is_design() || differ_cost > 0 {
                kinds.push(("differ-robot", "only the robot's", true, false, differ_cost));
                kinds.push(("differ-human", "only the human's", false, true, differ_cost));
            }
            for (tag, what, rv, hv, cost) in kinds {
                let mut pre = common.clone();
                pre.push(Lit { atom: r, pos: rv });
                pre.push(Lit { atom: h, pos: hv });
                actions.push(Action {
                    name: format!("check{i}-{tag}"),
                    note: format!("atom {i} {name}: {what}"),
                    pre,
                    eff: vec![Lit::pos(k)],
                    when: Vec::new(),
                    cost,
                });
            }
        }
        let title = match self.job.kind {
            Kind::Design { .. } if differ_cost > 0 => format!("Checks, chained in table order; both models must have stopped, after the design phase. Agreement costs 0, disagreement {differ_cost}: the optimal cost is the chosen design's MnGD."),
            Kind::Design { .. } => "Agreement checks (the disagreement checks are removed), cost 0, chained in table order; both models must have stopped, after the design phase (the first check needs design_allowed false).".to_string(),
            _ => format!(
                "Checks, chained in table order (atom i after atom i-1); both models must have stopped. Agreement costs {agree_cost}, disagreement {differ_cost}."
            ),
        };
        Block { title, actions }
    }

    fn init(&self) -> Vec<Group<u32>> {
        let pair = self.job.pair;
        let mut out = Vec::new();
        let design = self.is_design();
        for side in Side::BOTH {
            let atoms = if design {
                pair.model_init(side).to_vec()
            } else {
                pair.initial_state(side, self.job.design)
            };
            let copy = self.f.copy(side);
            out.push(Group {
                title: format!(
                    "The {}'s initial state{}, {} copy.",
                    side.name(),
                    if design || self.job.design.is_empty() {
                        ""
                    } else {
                        " after the design"
                    },
                    side.name()
                ),
                items: atoms.iter().map(|&a| copy + a).collect(),
            });
        }
        let mut flags = Vec::new();
        if design {
            flags.push(self.f.design_allowed());
            flags.push(self.f.unseen());
            flags.extend((1..=self.budget()).map(|t| self.f.budget(t)));
        } else {
            flags.push(self.f.human_can_act());
            if self.job.flat {
                flags.push(self.f.robot_can_act());
            }
        }
        out.push(Group {
            title: if design {
                "The design phase is open; no design seen yet; the whole budget is left.".into()
            } else if self.job.flat {
                "Both models may act.".into()
            } else {
                "The human's phase comes first.".into()
            },
            items: flags,
        });
        out
    }

    fn goal(&self) -> Vec<Group<Lit>> {
        let (gp, gn) = &self.job.pair.grounding.model(Side::Robot).goal.disjuncts[0];
        let goal = |side: Side| -> Vec<Lit> {
            let copy = self.f.copy(side);
            lits(copy, gp, true).chain(lits(copy, gn, false)).collect()
        };
        let n = self.job.pair.grounding.table.len();
        let mut out = vec![
            Group {
                title: "G over the robot's copy.".into(),
                items: goal(Side::Robot),
            },
            Group {
                title: "G over the human's copy.".into(),
                items: goal(Side::Human),
            },
            Group {
                title: "F^kappa: every atom compared.".into(),
                items: (0..n).map(|i| Lit::pos(self.f.k(i))).collect(),
            },
        ];
        if self.is_design() {
            let mut items: Vec<Lit> = (1..=self.budget())
                .map(|t| Lit::pos(self.f.spent(t)))
                .collect();
            items.push(Lit::pos(self.f.unseen()));
            items.push(Lit::neg(self.f.design_allowed()));
            out.push(Group {
                title: "F^tau+: the whole budget spent; unseen_design: not a design found before; the design phase over (also when F is empty)."
                    .into(),
                items,
            });
        }
        out
    }
}
