//! The explorer's plain data: options, panes, popups, the search as the explorer sees it, and
//! the candidates added in the explorer. No behaviour beyond small helpers.

use super::worker::Clock;
use crate::design::{Progress, SearchResult};
use crate::engine::{Bounds, EngineError, PlanSet, Reachability};
use crate::ground::{AtomId, Side};
use crate::pair::{Design, Limit, Modification, Pair, Target};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// How the explorer runs: tests turn the watcher off (or on) and freeze the clock.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    pub watch: bool,
    pub clock: Clock,
    /// The terminal size before the first resize event (for mouse hit-testing).
    pub size: (u16, u16),
    pub max_states: usize,
    /// The engine's memory limit.
    pub memory: crate::limits::MemoryLimit,
    /// Which plans' final states count at start-up (`p` cycles).
    pub plans: PlanSet,
    /// The engine's reachability search (`--engine`).
    pub reachability: Reachability,
    /// Nodes the symbolic fixpoint over every design may reach (`--max-joint-nodes`).
    pub max_joint_nodes: usize,
    /// With `Reachability::Auto`: the states a side's first explicit search may store before
    /// the engine turns to the joint fixpoint.
    pub auto_probe_states: usize,
    /// With `Reachability::Auto`: how many probes' time the joint fixpoint may take (0: no
    /// limit).
    pub auto_joint_probes: u32,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            watch: true,
            clock: Clock::System,
            size: (80, 24),
            max_states: crate::engine::DEFAULT_MAX_STATES,
            memory: crate::limits::MemoryLimit::process_default(),
            plans: PlanSet::All,
            reachability: EXPLORER_ENGINE,
            max_joint_nodes: crate::engine::JOINT_MAX_NODES,
            auto_probe_states: crate::engine::AUTO_PROBE_STATES,
            auto_joint_probes: crate::engine::AUTO_JOINT_PROBES,
        }
    }
}

/// The explorer's engine when `--engine` is not given (docs/tui.md says why).
pub const EXPLORER_ENGINE: Reachability = Reachability::Explicit;

/// The panes the keyboard can be in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pane {
    Mods,
    Suggestions,
    Atoms,
    /// The witness: focused, it shows every atom and plan step and scrolls.
    Witness,
}

/// Which bound's witness is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    Lower,
    Upper,
}

/// The bounds of one design, as the worker computed them.
#[derive(Clone, Debug)]
pub struct Computed {
    pub design: Design,
    pub names: Vec<String>,
    pub result: Result<Bounds, EngineError>,
    pub took: Duration,
    /// Which load of the pair (or choice of plan set) it belongs to.
    pub epoch: u64,
    /// What answered, as [`crate::engine::Engine::describe`] said once the bounds were in.
    pub engine: String,
}

/// The design search, as far as the explorer knows.
#[derive(Clone, Debug)]
pub enum SearchState {
    Idle,
    Running {
        started: Instant,
        progress: Option<Progress>,
        limits: (Limit, Limit),
    },
    Done {
        result: SearchResult,
        took: Duration,
        limits: (Limit, Limit),
    },
    Failed(String),
}

/// The design frontier (`f`), as far as the explorer knows.
#[derive(Clone, Debug)]
pub enum FrontierState {
    Idle,
    Running {
        started: Instant,
        progress: Option<Progress>,
        /// What the result will belong to (as in `Done`), fixed when the job starts.
        epoch: u64,
        candidates: usize,
    },
    Done {
        frontier: crate::design::frontier::Frontier,
        took: Duration,
        /// The load (or plan set) and the number of candidates it was computed for: a new
        /// candidate or a reload makes it stale.
        epoch: u64,
        candidates: usize,
    },
    Failed(String),
}

/// A popup over the main screen; it gets the keys while open.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Overlay {
    Help {
        scroll: u16,
    },
    Explain {
        scroll: u16,
    },
    /// `/`: search every atom of F.
    Find {
        query: String,
        sel: usize,
    },
    /// Choose how a new candidate modification treats an atom.
    NewCandidate {
        atom: AtomId,
        sel: usize,
    },
    /// `w`: where to write the manifest; `confirm` once the file exists, with what the write
    /// changes in the existing manifest.
    Write {
        path: String,
        confirm: Vec<PathBuf>,
        changes: Option<String>,
        error: Option<String>,
    },
    /// `f`: the design frontier, computed in the background; `sel` is the selected point.
    Frontier {
        sel: usize,
    },
    /// At start-up: restore the unwritten work a stopped explorer saved?
    Restore(Box<super::recovery::Recovered>),
}

/// The six kinds of new candidate, in the order the popup lists them.
pub const CANDIDATE_KINDS: [(bool, Target); 6] = [
    (true, Target::Both),
    (true, Target::Robot),
    (true, Target::Human),
    (false, Target::Both),
    (false, Target::Robot),
    (false, Target::Human),
];

/// A candidate modification added in the explorer: kept by atom *name* so it can be re-added
/// after a reload.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Extra {
    pub name: String,
    pub atom: String,
    pub add: bool,
    pub target: Target,
}

/// One line of the initial-states pane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AtomRow {
    RobotOnly(AtomId),
    HumanOnly(AtomId),
    Shared(AtomId),
    /// "N shared atoms folded".
    Folded(usize),
}

impl AtomRow {
    pub fn atom(self) -> Option<AtomId> {
        match self {
            AtomRow::RobotOnly(a) | AtomRow::HumanOnly(a) | AtomRow::Shared(a) => Some(a),
            AtomRow::Folded(_) => None,
        }
    }
}

/// Facts about the loaded pair that drawing needs and that do not change with the design.
#[derive(Clone, Debug)]
pub struct PairInfo {
    /// For each atom: the modifications that add (`true`) or remove (`false`) it.
    pub touches: Vec<Vec<(u32, bool)>>,
    pub actions: [usize; 2],
}

impl PairInfo {
    pub(crate) fn of(pair: &Pair) -> PairInfo {
        let mut touches = vec![Vec::new(); pair.grounding.table.len()];
        for (i, m) in pair.modifications.iter().enumerate() {
            for &a in &m.add {
                if let Some(t) = touches.get_mut(a as usize) {
                    t.push((i as u32, true));
                }
            }
            for &a in &m.remove {
                if let Some(t) = touches.get_mut(a as usize) {
                    t.push((i as u32, false));
                }
            }
        }
        PairInfo {
            touches,
            actions: [
                pair.grounding.model(Side::Robot).actions.len(),
                pair.grounding.model(Side::Human).actions.len(),
            ],
        }
    }
}

/// What the worker is busy with.
#[derive(Clone, Debug)]
pub(crate) struct Running {
    pub generation: u64,
    pub search: bool,
    /// A [`super::worker::Job::Warm`]: nothing the user asked for waits on it.
    pub warm: bool,
    pub started: Instant,
}

/// A message in the status line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Notice {
    pub text: String,
    pub error: bool,
}

/// The name of a new candidate: the SPEC §3 default names for target `both`.
pub fn candidate_name(atom: &str, add: bool, target: Target) -> String {
    let verb = if add { "add" } else { "remove" };
    match target {
        Target::Both => format!("{verb} {atom}"),
        Target::Robot => format!("{verb} {atom} for robot"),
        Target::Human => format!("{verb} {atom} for human"),
    }
}

/// Append an explorer-made candidate to a pair; false if its atom is not in F.
pub(crate) fn push_extra(pair: &mut Pair, e: &Extra) -> bool {
    let Some(id) = pair.grounding.table.id_by_name(&e.atom) else {
        return false;
    };
    let (add, remove) = if e.add {
        (vec![id], vec![])
    } else {
        (vec![], vec![id])
    };
    pair.modifications.push(Modification {
        name: e.name.clone(),
        description: Some("added in the explorer".into()),
        cost: 1,
        add,
        remove,
        target: e.target,
        ..Default::default()
    });
    true
}
