//! The model pair: two models grounded together, with the candidate modifications of the
//! design problem (SPEC §3), loaded from a `pair.toml` manifest or from four file paths.

mod candidates;
pub mod edit;
pub mod generate;
mod load;
mod manifest;

pub use candidates::{Design, Modification, Target, default_candidates, restore_human_candidates};
pub use load::{Disk, FileSource, load_files, load_manifest, load_manifest_with_progress};
pub use manifest::{ManifestOut, ModificationOut};

use crate::diag::Diagnostic;
use crate::ground::{AtomId, Grounding, Side};
use crate::pddl::{Domain, Problem};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Limit on a bound in the design search: a number, or `any`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    AtMost(usize),
    Any,
}

impl Limit {
    pub fn allows(self, v: usize) -> bool {
        match self {
            Limit::Any => true,
            Limit::AtMost(k) => v <= k,
        }
    }
    /// What a limit may be, for messages.
    pub const ACCEPTED: &str = "a whole number from 0 to 18446744073709551615, or \"any\"";

    pub fn parse(s: &str) -> Option<Limit> {
        s.parse().ok()
    }
}

impl std::str::FromStr for Limit {
    /// What was expected and what was found, e.g. for a command-line flag.
    type Err = String;
    fn from_str(s: &str) -> Result<Limit, String> {
        match s {
            "any" => Ok(Limit::Any),
            _ => s
                .parse()
                .map(Limit::AtMost)
                .map_err(|_| format!("expected {}, found `{s}`", Limit::ACCEPTED)),
        }
    }
}

impl std::fmt::Display for Limit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Limit::Any => write!(f, "any"),
            Limit::AtMost(k) => write!(f, "{k}"),
        }
    }
}

/// The four files of a pair, as paths.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PairFiles {
    pub manifest: Option<PathBuf>,
    pub robot_domain: PathBuf,
    pub robot_problem: PathBuf,
    pub human_domain: Option<PathBuf>,
    pub human_problem: PathBuf,
}

impl PairFiles {
    pub fn human_domain(&self) -> &Path {
        self.human_domain.as_deref().unwrap_or(&self.robot_domain)
    }
    /// Every file the pair is read from (for watching).
    pub fn all(&self) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = self.manifest.iter().cloned().collect();
        v.extend([
            self.robot_domain.clone(),
            self.robot_problem.clone(),
            self.human_domain().to_path_buf(),
            self.human_problem.clone(),
        ]);
        v.dedup();
        v
    }
}

/// A loaded, grounded model pair.
#[derive(Debug, Clone)]
pub struct Pair {
    pub name: String,
    pub description: Option<String>,
    pub files: PairFiles,
    pub grounding: Grounding,
    pub domains: [Arc<Domain>; 2],
    pub problems: [Arc<Problem>; 2],
    pub modifications: Vec<Modification>,
    /// Whether the modifications are the defaults of SPEC §3 (the manifest named none).
    pub default_modifications: bool,
    pub max_lower: Option<Limit>,
    pub max_upper: Option<Limit>,
}

/// The five domains of the paper's benchmark set, as its folders are named.
pub const PAPER_DOMAINS: [&str; 5] = [
    "Blocksworld",
    "Depot",
    "Elevator",
    "Logistics",
    "Zenotravel",
];

/// The files of one pair of the paper's benchmark set: `dom.pddl` for both models, robot
/// `probN.pddl`, human `probN_copyK.pddl`.
pub fn paper_pair_files(domain_dir: &Path, problem: usize, copy: usize) -> PairFiles {
    PairFiles {
        manifest: None,
        robot_domain: domain_dir.join("dom.pddl"),
        robot_problem: domain_dir.join(format!("prob{problem}.pddl")),
        human_domain: None,
        human_problem: domain_dir.join(format!("prob{problem}_copy{copy}.pddl")),
    }
}

impl Pair {
    pub fn model_init(&self, side: Side) -> &[AtomId] {
        &self.grounding.models[side.index()].init
    }

    /// `Λ(M, ξ)`: the initial state of one model after a design; adds win over removes.
    pub fn initial_state(&self, side: Side, design: &Design) -> Vec<AtomId> {
        let mut s: BTreeSet<AtomId> = self.model_init(side).iter().copied().collect();
        let mods: Vec<&Modification> = design
            .ids()
            .iter()
            .filter_map(|&i| self.modifications.get(i as usize))
            .filter(|m| m.target.applies_to(side))
            .collect();
        for m in &mods {
            for a in &m.remove {
                s.remove(a);
            }
        }
        for m in &mods {
            s.extend(m.add.iter().copied());
        }
        s.into_iter().collect()
    }

    /// The ground actions a design takes away from one side's model, sorted.
    pub fn disabled_actions(&self, side: Side, design: &Design) -> Vec<u32> {
        let mut out: Vec<u32> = design
            .ids()
            .iter()
            .filter_map(|&i| self.modifications.get(i as usize))
            .flat_map(|m| m.disabled[side.index()].iter().copied())
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Whether some candidate changes actions (which the paper's compilations cannot say).
    pub fn has_action_modifications(&self) -> bool {
        self.modifications.iter().any(|m| !m.disable.is_empty())
    }

    pub fn modification_id(&self, name: &str) -> Option<u32> {
        self.modifications
            .iter()
            .position(|m| m.name == name)
            .map(|i| i as u32)
    }

    /// A design from modification names; unknown names are an error listing the known ones.
    pub fn design_from_names<S: AsRef<str>>(&self, names: &[S]) -> Result<Design, Diagnostic> {
        let mut ids = Vec::new();
        for n in names {
            let n = n.as_ref();
            match self.modification_id(n) {
                Some(i) => ids.push(i),
                None => {
                    let known: Vec<&str> =
                        self.modifications.iter().map(|m| m.name.as_str()).collect();
                    let mut d = Diagnostic::plain(format!("no modification named `{n}`"));
                    d = match crate::diag::did_you_mean(n, known.iter().copied()) {
                        Some(m) => d.help(format!("did you mean `{m}`?")),
                        None => d.help(format!(
                            "the pair has: {}",
                            if known.is_empty() {
                                "none".to_string()
                            } else {
                                known.join(", ")
                            }
                        )),
                    };
                    return Err(d);
                }
            }
        }
        Ok(Design::new(ids))
    }

    pub fn design_names(&self, d: &Design) -> Vec<String> {
        let mut v: Vec<String> = d
            .ids()
            .iter()
            .filter_map(|&i| self.modifications.get(i as usize))
            .map(|m| m.name.clone())
            .collect();
        v.sort();
        v
    }

    /// The cost of a design. Loading checks that all candidates' costs add up within a
    /// u64, so this cannot overflow for a loaded pair; candidates added since (or a hand-built
    /// pair) saturate at `u64::MAX` rather than wrap.
    pub fn design_cost(&self, d: &Design) -> u64 {
        d.ids()
            .iter()
            .filter_map(|&i| self.modifications.get(i as usize))
            .fold(0u64, |sum, m| sum.saturating_add(m.cost))
    }

    /// Replace the candidate modifications (e.g. with [`restore_human_candidates`]).
    pub fn set_modifications(&mut self, mods: Vec<Modification>) {
        self.modifications = mods;
    }
}
