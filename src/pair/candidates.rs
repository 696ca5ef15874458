//! The candidate modifications of the design problem (SPEC §3) and designs over them: who a
//! modification targets, the default and restore-human candidate sets, and how a manifest's
//! `disable` names resolve to ground actions.

use crate::ground::{self, AtomId, Grounding, Side};
use std::collections::HashMap;

/// Who sees a modification: the environment changes for both, or only one model changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Target {
    #[default]
    Both,
    Robot,
    Human,
}

impl Target {
    pub fn parse(s: &str) -> Option<Target> {
        match s {
            "both" => Some(Target::Both),
            "robot" => Some(Target::Robot),
            "human" => Some(Target::Human),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Target::Both => "both",
            Target::Robot => "robot",
            Target::Human => "human",
        }
    }
    pub fn applies_to(self, side: Side) -> bool {
        matches!(
            (self, side),
            (Target::Both, _) | (Target::Robot, Side::Robot) | (Target::Human, Side::Human)
        )
    }
}

/// One candidate modification of the initial states.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Modification {
    pub name: String,
    pub description: Option<String>,
    pub cost: u64,
    pub add: Vec<AtomId>,
    pub remove: Vec<AtomId>,
    pub target: Target,
    /// Actions taken away (SPEC §6, a design beyond the initial state), as the manifest
    /// names them: a schema (`spray`, every ground instance) or a ground action
    /// (`(spray garden-hose seedlings)`).
    pub disable: Vec<String>,
    /// The ground actions `disable` names, per side (indices into that model's actions);
    /// empty for a side the target leaves alone.
    pub disabled: [Vec<u32>; 2],
}

/// A design: a set of modifications, as sorted indices into [`Pair::modifications`].
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Design(Vec<u32>);

impl Design {
    pub fn new(mut ids: Vec<u32>) -> Self {
        ids.sort_unstable();
        ids.dedup();
        Design(ids)
    }
    pub fn empty() -> Self {
        Design(Vec::new())
    }
    pub fn ids(&self) -> &[u32] {
        &self.0
    }
    pub fn contains(&self, id: u32) -> bool {
        self.0.binary_search(&id).is_ok()
    }
    pub fn len(&self) -> usize {
        self.0.len()
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    pub fn toggled(&self, id: u32) -> Design {
        let mut v = self.0.clone();
        match v.binary_search(&id) {
            Ok(i) => {
                v.remove(i);
            }
            Err(i) => v.insert(i, id),
        }
        Design(v)
    }
}

/// SPEC §3: for each atom in `I^R Δ I^H`, "add it to both" and "remove it from both".
pub fn default_candidates(g: &Grounding) -> Vec<Modification> {
    let (r, h) = (&g.models[0].init, &g.models[1].init);
    let mut diff: Vec<AtomId> = r
        .iter()
        .filter(|a| h.binary_search(a).is_err())
        .chain(h.iter().filter(|a| r.binary_search(a).is_err()))
        .copied()
        .collect();
    diff.sort_unstable();
    let mut out = Vec::new();
    for a in diff {
        let n = g.table.name(a);
        out.push(Modification {
            name: format!("add {n}"),
            description: None,
            cost: 1,
            add: vec![a],
            remove: vec![],
            target: Target::Both,
            ..Default::default()
        });
        out.push(Modification {
            name: format!("remove {n}"),
            description: None,
            cost: 1,
            add: vec![],
            remove: vec![a],
            target: Target::Both,
            ..Default::default()
        });
    }
    out
}

/// The paper's candidates (its benchmark README): add to the human's initial state each atom
/// of the robot's that the human lacks.
pub fn restore_human_candidates(g: &Grounding) -> Vec<Modification> {
    let (r, h) = (&g.models[0].init, &g.models[1].init);
    r.iter()
        .filter(|a| h.binary_search(a).is_err())
        .map(|&a| Modification {
            name: format!("restore {}", g.table.name(a)),
            description: None,
            cost: 1,
            add: vec![a],
            remove: vec![],
            target: Target::Human,
            ..Default::default()
        })
        .collect()
}

/// The ground actions of one model by the names a manifest's `disable` may use: a schema
/// (`spray`, every ground instance) or one ground action (`(spray garden-hose seedlings)`);
/// letter case and spacing do not matter. Built once per load, so that resolving many
/// candidates does not rescan (and re-lowercase) every action for each name.
pub(super) struct ActionNames {
    ground: HashMap<String, Vec<u32>>,
    schema: HashMap<String, Vec<u32>>,
}

impl ActionNames {
    pub(super) fn new(model: &ground::GroundModel) -> Self {
        let mut names = ActionNames {
            ground: HashMap::new(),
            schema: HashMap::new(),
        };
        for (i, a) in model.actions.iter().enumerate() {
            let n = a.name.to_lowercase();
            let schema = n
                .trim_start_matches('(')
                .split([' ', ')'])
                .next()
                .unwrap_or("")
                .to_string();
            names.schema.entry(schema).or_default().push(i as u32);
            names.ground.entry(n).or_default().push(i as u32);
        }
        names
    }

    /// The ground actions `name` names, in index order.
    pub(super) fn named(&self, name: &str) -> Vec<u32> {
        let want = name
            .to_lowercase()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        let map = if want.starts_with('(') {
            &self.ground
        } else {
            &self.schema
        };
        map.get(&want).cloned().unwrap_or_default()
    }
}
