//! The `e` screen: the definitions of SPEC §2–3 with the current pair's numbers filled in, so
//! a class can follow them on a live example.

use super::app::{App, SearchState};
use super::ui::design_label;
use crate::design::Outcome;
use crate::engine::Status;

/// Paragraphs: (heading, text). Drawn with wrapping.
pub fn paragraphs(app: &App) -> Vec<(String, String)> {
    let pair = app.pair();
    let f = pair.grounding.table.num_visible();
    let files = &pair.files;
    let name = |p: &std::path::Path| super::source::short_path(p, files);
    let design = app.design_names();
    let dlabel = design_label(&design);
    let (l, k) = app.search_limits();
    let mut out = Vec::new();
    out.push((
        format!("The two models of {}", pair.name),
        format!(
            "The robot's model M^R ({} + {}) and the human's model of the robot M^H ({} + {}) \
             share one goal. F is every ground atom of either model, static atoms included: \
             here |F| = {f}. A candidate modification changes initial states; the current \
             design is {dlabel}, cost {}.",
            name(&files.robot_domain),
            name(&files.robot_problem),
            name(files.human_domain()),
            name(&files.human_problem),
            pair.design_cost(app.design()),
        ),
    ));
    let b = app.bounds();
    let finals = match b {
        Some(b) => match (b.human_final_states, b.robot_final_states) {
            (Some(h), Some(r)) => {
                let pairs = h * r;
                format!(
                    "Under {dlabel} the human's model has {h} final state{} and the robot's {r}, \
                     so there {} {pairs} pair{} (s, t) to compare.",
                    if h == 1 { "" } else { "s" },
                    if pairs == 1 { "is" } else { "are" },
                    if pairs == 1 { "" } else { "s" },
                )
            }
            _ => format!(
                "Under {dlabel} the models have too many states to store them all, and the \
                 final states were not counted: the bounds were squeezed between the delete \
                 relaxation and a pair of final states that meets it (docs/concepts.md §13)."
            ),
        },
        None => "(the bounds of the current design are still being computed)".into(),
    };
    out.push((
        "Final states RG(M)".into(),
        format!(
            "Every state reachable from M's initial state that satisfies the goal. There are \
             infinitely many plans but finitely many final states, so the bounds range over \
             these. {finals}"
        ),
    ));
    if app.plans() != crate::engine::PlanSet::All {
        out.push((
            format!(
                "Only {} count (p changes this)",
                crate::tui::app::plans_label(app.plans())
            ),
            "Beyond the paper (SPEC §6): people do not expect absurd detours, so here a final \
             state counts only if its cheapest plan from the model's initial state is cheap \
             enough: of optimal cost, or within the slack of the optimum. Action costs come \
             from :action-costs (1 per action without them); each model has its own optimum. \
             The numbers above are for these final states."
                .into(),
        ));
    }
    out.push((
        "GSD: goal state divergence".into(),
        "For a plan π^H the human expects and the plan π^R the robot runs, GSD is the set of \
         atoms on which their final states s and t differ: SD(s, t) = s Δ t (atoms true in one \
         and false in the other)."
            .into(),
    ));
    let (lo, hi) = match b.and_then(|b| Some((b.lower_value()?, b.upper_value()?))) {
        Some((lo, hi)) => (lo.to_string(), hi.to_string()),
        None => ("undefined".into(), "undefined".into()),
    };
    out.push((
        "MnGD, the lower bound".into(),
        format!(
            "MnGD = min |s Δ t| over s ∈ RG(M^H), t ∈ RG(M^R): even for the luckiest choice of \
             plans, the final states differ on this many atoms. Here MnGD = {lo}."
        ),
    ));
    out.push((
        "MxGD, the upper bound".into(),
        format!(
            "MxGD = max |s Δ t| over the same pairs: the worst case. Here MxGD = {hi}. So \
             whatever plans the human expects and the robot runs, {lo} ≤ |GSD| ≤ {hi}; the gap \
             MxGD − MnGD is how much the outcome depends on which plans are chosen. MxGD = 0 \
             guarantees no divergence at all."
        ),
    ));
    if let Some(b) = b
        && b.status != Status::Ok
    {
        out.push((
            "Undefined bounds".into(),
            format!(
                "If either model has no plan, RG is empty and the bounds are undefined: here \
                 the status is {}. A design that leaves a model without a plan never qualifies.",
                b.status.name()
            ),
        ));
    }
    let qualifies = match b.and_then(|b| Some((b.lower_value()?, b.upper_value()?))) {
        Some((lo, hi)) => {
            let ok = l.allows(lo) && k.allows(hi);
            format!(
                "The current design {dlabel} has MnGD {lo} ≤ {l}? {}; MxGD {hi} ≤ {k}? {}: it {} \
                 within the limits.",
                yes(l.allows(lo)),
                yes(k.allows(hi)),
                if ok { "is" } else { "is not" }
            )
        }
        None => "The current design does not give both models a plan, so it cannot qualify.".into(),
    };
    let last = match app.search_state() {
        SearchState::Done { result, .. } => match &result.outcome {
            Outcome::Found { cost, designs } => format!(
                " The last search found {} cheapest design{} at cost {cost}.",
                designs.len(),
                if designs.len() == 1 { "" } else { "s" }
            ),
            Outcome::None(r) => format!(
                " The last search found no qualifying design ({}).",
                r.name()
            ),
        },
        _ => " Press s to search.".into(),
    };
    out.push((
        "The design problem".into(),
        format!(
            "Candidate modifications U (here {}) each add and remove atoms of the initial \
             states, for both models or for one, at a cost. A design ξ ⊆ U applies some of them \
             (adds win over removes). An (l, k)-bounded minimal design is a cheapest ξ with \
             MnGD ≤ l and MxGD ≤ k after the design; here l = {l} and k = {k}. {qualifies}{last}",
            pair.modifications.len()
        ),
    ));
    let engine = match app.engine_description() {
        Some(d) => format!("For these numbers: {d}."),
        None => "(the bounds of the current design are still being computed)".into(),
    };
    out.push((
        format!(
            "Which engine answered (--engine {})",
            crate::tui::app::reachability_label(app.reachability())
        ),
        format!(
            "explicit searches each design's initial state state by state; symbolic-joint \
             holds one fixpoint of BDDs over every design at once, each candidate a variable, so \
             a toggle only restricts it (a cofactor) instead of searching; symbolic per design \
             searches with BDDs from each initial state; auto searches explicitly while a model \
             has few states and turns to the joint fixpoint when it has many. Every engine \
             gives the same numbers. {engine}"
        ),
    ));
    out
}

fn yes(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}
