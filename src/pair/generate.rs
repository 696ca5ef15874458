//! Seeded pairs built from one planning problem (e.g. an IPC STRIPS problem), for timing the
//! design methods on state spaces larger than the samples'.
//!
//! The robot's model is the problem as written. The human's is the same domain with a copy
//! of the problem whose initial state *lacks* one or two of the robot's fluent atoms and
//! *gains* as many others: each gained atom is, where one exists, a "sibling" of a lacked one
//! (same predicate and first argument, e.g. `(at truck1 l2)` for `(at truck1 l1)`), so the
//! human believes an object is elsewhere rather than in two places at once; this keeps the
//! human's model meaningful (its mutex groups balanced) and its state space near the
//! robot's. Only fluent atoms of the grounded table are chosen (atoms some action changes),
//! so a difference is one that plans can notice, and every atom is one the grounding already
//! has, so the pair's grounding equals the robot task's. The goal is the robot's.
//!
//! The candidates (5–9 of them, costs 1–2) mix what a design search must tell apart: one per
//! difference that undoes it on the human's side (restore a lacked atom, remove a gained one,
//! cost 1), the same fixes made to the world instead (target `both` or `robot`, cost 2), and
//! decoys that add or remove other fluent atoms. The same seed always gives the same pair:
//! the choices come from a splitmix64 sequence over the table's atoms in id order.

use super::{Disk, FileSource, Modification, Pair, PairFiles, Target, load_files};
use crate::diag::{Diagnostic, Diagnostics, Source};
use crate::ground::{AtomId, FluentTable};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The fewest and most candidates a generated pair has.
pub const CANDIDATES: std::ops::RangeInclusive<usize> = 5..=9;

/// A small deterministic generator (splitmix64): the same seed, the same choices, on every
/// platform and release.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    /// One element of a non-empty slice.
    fn pick<T: Copy>(&mut self, v: &[T]) -> Option<T> {
        (!v.is_empty()).then(|| v[self.below(v.len())])
    }
}

/// The disk, except for one file held in memory (the human's problem).
struct WithFile {
    path: PathBuf,
    text: String,
}

impl FileSource for WithFile {
    fn read(&self, path: &Path) -> Result<Arc<Source>, Diagnostic> {
        if path == self.path {
            Ok(Source::new(path, self.text.clone()))
        } else {
            Disk.read(path)
        }
    }
}

/// A pair from `problem` (over `domain`): the human's initial state differs by a few atoms
/// chosen from `seed`, with `candidates` modifications (clamped to [`CANDIDATES`]). The
/// human's problem exists only in memory, at `<problem>.human-<seed>.pddl` beside it.
pub fn ipc_pair(
    domain: &Path,
    problem: &Path,
    seed: u64,
    candidates: usize,
) -> Result<Pair, Diagnostics> {
    let n = candidates.clamp(*CANDIDATES.start(), *CANDIDATES.end());
    pair_with_candidates(domain, problem, seed, n)
}

/// [`ipc_pair`] with `candidates` modifications as asked (at least 1), for scaling the
/// design search in the number of candidates; fewer if the problem has too few atoms.
pub fn ipc_pair_scaled(
    domain: &Path,
    problem: &Path,
    seed: u64,
    candidates: usize,
) -> Result<Pair, Diagnostics> {
    pair_with_candidates(domain, problem, seed, candidates.max(1))
}

/// `problem` (over `domain`) on both sides, read from disk: what the generators start from.
fn problem_against_itself(domain: &Path, problem: &Path) -> Result<Pair, Diagnostics> {
    load_files(
        PairFiles {
            manifest: None,
            robot_domain: domain.to_path_buf(),
            robot_problem: problem.to_path_buf(),
            human_domain: None,
            human_problem: problem.to_path_buf(),
        },
        &Disk,
    )
}

fn pair_with_candidates(
    domain: &Path,
    problem: &Path,
    seed: u64,
    candidates: usize,
) -> Result<Pair, Diagnostics> {
    let robot = problem_against_itself(domain, problem)?;
    let mut rng = SplitMix(seed);
    let diff = choose_difference(&robot, &mut rng)?;
    let table = &robot.grounding.table;
    let mut human_init: Vec<AtomId> = robot
        .model_init(crate::ground::Side::Robot)
        .iter()
        .copied()
        .filter(|a| !diff.lacked.contains(a))
        .chain(diff.gained.iter().copied())
        .collect();
    human_init.sort_unstable();
    let src = &robot.problems[0].source;
    let init_text: Vec<&str> = human_init.iter().map(|&a| table.name(a)).collect();
    let text = replace_init(&src.text, &init_text).ok_or_else(|| {
        Diagnostics::from(Diagnostic::plain(format!(
            "{}: no `(:init ...)` section to copy",
            problem.display()
        )))
    })?;
    let mut human_path = problem.as_os_str().to_owned();
    human_path.push(format!(".human-{seed}.pddl"));
    let fs = WithFile {
        path: PathBuf::from(human_path),
        text,
    };
    let mut pair = load_files(
        PairFiles {
            manifest: None,
            robot_domain: domain.to_path_buf(),
            robot_problem: problem.to_path_buf(),
            human_domain: None,
            human_problem: fs.path.clone(),
        },
        &fs,
    )?;
    let mods = candidate_set(&pair, &robot.grounding.table, &diff, &mut rng, candidates);
    pair.set_modifications(mods);
    pair.default_modifications = false;
    pair.name = format!(
        "{}/s{seed}",
        problem
            .file_stem()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned())
    );
    Ok(pair)
}

/// What the human's initial state lacks and gains, relative to the robot's.
struct Difference {
    lacked: Vec<AtomId>,
    gained: Vec<AtomId>,
    /// Fluent atoms the robot's initial state holds / does not hold (decoys come from them).
    fluent_in: Vec<AtomId>,
    fluent_out: Vec<AtomId>,
}

fn choose_difference(robot: &Pair, rng: &mut SplitMix) -> Result<Difference, Diagnostics> {
    let table = &robot.grounding.table;
    let init = robot.model_init(crate::ground::Side::Robot);
    let fluent = |a: &AtomId| !table.is_static[*a as usize];
    let fluent_in: Vec<AtomId> = init.iter().copied().filter(fluent).collect();
    let fluent_out: Vec<AtomId> = (0..table.len() as AtomId)
        .filter(|a| fluent(a) && init.binary_search(a).is_err())
        .collect();
    if fluent_in.is_empty() || fluent_out.is_empty() {
        return Err(Diagnostic::plain(
            "the problem has no fluent atom to take from or give to the human's initial state",
        )
        .into());
    }
    let (mut lacked, mut gained) = (Vec::new(), Vec::new());
    for _ in 0..1 + rng.below(2) {
        let Some(a) = rng.pick(&fluent_in) else { break };
        if lacked.contains(&a) {
            continue;
        }
        lacked.push(a);
        let (pa, pb) = (&table.atoms[a as usize], |b: &AtomId| {
            &table.atoms[*b as usize]
        });
        let siblings: Vec<AtomId> = fluent_out
            .iter()
            .copied()
            .filter(|b| {
                let b = pb(b);
                b.predicate == pa.predicate && b.args.first() == pa.args.first()
            })
            .filter(|b| !gained.contains(b))
            .collect();
        let same_predicate: Vec<AtomId> = fluent_out
            .iter()
            .copied()
            .filter(|b| pb(b).predicate == pa.predicate && !gained.contains(b))
            .collect();
        let pool = if !siblings.is_empty() {
            siblings
        } else if !same_predicate.is_empty() {
            same_predicate
        } else {
            fluent_out.clone()
        };
        if let Some(b) = rng.pick(&pool)
            && !gained.contains(&b)
        {
            gained.push(b);
        }
    }
    Ok(Difference {
        lacked,
        gained,
        fluent_in,
        fluent_out,
    })
}

/// One candidate over `atom` of the robot task's table, named and resolved in the pair's
/// (the same atoms, but looked up by name rather than trusting the ids to agree); `None` if
/// the pair's table lacks it.
fn modification(
    pair: &Pair,
    from: &FluentTable,
    verb: &str,
    atom: AtomId,
    target: Target,
    cost: u64,
) -> Option<Modification> {
    let atom = pair.grounding.table.id_by_name(from.name(atom))?;
    let (add, remove) = if verb == "add" {
        (vec![atom], vec![])
    } else {
        (vec![], vec![atom])
    };
    Some(Modification {
        name: format!(
            "{verb} {} ({})",
            pair.grounding.table.name(atom),
            target.name()
        ),
        cost,
        add,
        remove,
        target,
        ..Default::default()
    })
}

/// The fixes on the human's side, the same fixes made to the world, then decoys, up to
/// `n` of them; no two with the same name.
fn candidate_set(
    pair: &Pair,
    from: &FluentTable,
    diff: &Difference,
    rng: &mut SplitMix,
    n: usize,
) -> Vec<Modification> {
    let mut out: Vec<Modification> = Vec::new();
    let push = |out: &mut Vec<Modification>, m: Option<Modification>| {
        let Some(m) = m else { return };
        if out.len() < n && !out.iter().any(|o| o.name == m.name) {
            out.push(m);
        }
    };
    for &a in &diff.lacked {
        push(
            &mut out,
            modification(pair, from, "add", a, Target::Human, 1),
        );
    }
    for &a in &diff.gained {
        push(
            &mut out,
            modification(pair, from, "remove", a, Target::Human, 1),
        );
    }
    // The world made to match the human: take the lacked atom from both, or give the robot
    // what the human gained.
    if let Some(a) = rng.pick(&diff.lacked) {
        push(
            &mut out,
            modification(pair, from, "remove", a, Target::Both, 2),
        );
    }
    if let Some(a) = rng.pick(&diff.gained) {
        push(
            &mut out,
            modification(pair, from, "add", a, Target::Robot, 2),
        );
    }
    // Decoys: other fluent atoms, any target, cost 1 or 2. Bounded tries: a tiny table may
    // not have enough distinct ones.
    let targets = [Target::Human, Target::Robot, Target::Both];
    for _ in 0..64.max(8 * n) {
        if out.len() >= n {
            break;
        }
        let cost = 1 + rng.below(2) as u64;
        let target = targets[rng.below(targets.len())];
        let m = if rng.below(2) == 0 {
            rng.pick(&diff.fluent_out)
                .and_then(|a| modification(pair, from, "add", a, target, cost))
        } else {
            rng.pick(&diff.fluent_in)
                .and_then(|a| modification(pair, from, "remove", a, target, cost))
        };
        push(&mut out, m);
    }
    out
}

/// `text` with the contents of its `(:init ...)` section replaced by `atoms`, one a line;
/// `None` if it has no such section (or its parentheses do not close).
fn replace_init(text: &str, atoms: &[&str]) -> Option<String> {
    let lower = text.to_ascii_lowercase();
    let start = lower.find("(:init")?;
    let body = start + "(:init".len();
    let mut depth = 1usize;
    let mut end = None;
    for (i, c) in text[body..].char_indices() {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    end = Some(body + i);
                    break;
                }
            }
            _ => {}
        }
    }
    let end = end?;
    let mut out = String::with_capacity(text.len());
    out.push_str(&text[..body]);
    for a in atoms {
        out.push_str("\n    ");
        out.push_str(a);
    }
    out.push_str("\n  ");
    out.push_str(&text[end..]);
    Some(out)
}

/// The fewest and most candidates [`vehicle_moves_pair`] makes.
pub const MOVES: std::ops::RangeInclusive<usize> = 5..=8;

/// The explorer's toggle benchmark (a Logistics-sized pair): `problem` (over `domain`) on
/// both sides, with `candidates` modifications (clamped to [`MOVES`]) that move the robot's
/// vehicles. A *vehicle* is an object something can be `(in X vehicle)`; a move takes
/// `(at v p)` of the initial state away and adds `(at v q)` for another place `q` the
/// grounding can reach, for the robot's model only (target `robot`: the human does not see
/// it) or for both. Each vehicle gets one destination, so any design keeps one place per
/// vehicle. When the vehicles give fewer moves than asked, packages (objects something is
/// `in`) are moved the same way, one destination each. Costs are 1 or 2. The same seed
/// always gives the same pair (splitmix64 over the table's atoms in id order).
pub fn vehicle_moves_pair(
    domain: &Path,
    problem: &Path,
    seed: u64,
    candidates: usize,
) -> Result<Pair, Diagnostics> {
    let mut pair = problem_against_itself(domain, problem)?;
    let n = candidates.clamp(*MOVES.start(), *MOVES.end());
    let mut rng = SplitMix(seed);
    let table = &pair.grounding.table;
    let words = |a: usize| -> Vec<&str> {
        table.names[a]
            .trim_matches(|c| c == '(' || c == ')')
            .split_whitespace()
            .collect()
    };
    // (predicate, first argument, second argument) of every two-argument atom.
    let pairs: Vec<(AtomId, [&str; 3])> = (0..table.len())
        .filter_map(|a| match words(a).as_slice() {
            [p, x, y] => Some((a as AtomId, [*p, *x, *y])),
            _ => None,
        })
        .collect();
    let mut vehicles: Vec<&str> = pairs
        .iter()
        .filter(|(_, w)| w[0] == "in")
        .map(|(_, w)| w[2])
        .collect();
    let mut packages: Vec<&str> = pairs
        .iter()
        .filter(|(_, w)| w[0] == "in")
        .map(|(_, w)| w[1])
        .collect();
    vehicles.sort_unstable();
    vehicles.dedup();
    packages.sort_unstable();
    packages.dedup();
    let init = pair.model_init(crate::ground::Side::Robot);
    // Per object, where it is and one other place it may go (chosen from the seed).
    let mut moves_of = |objects: &[&str]| -> Vec<(AtomId, AtomId)> {
        let mut out = Vec::new();
        for o in objects {
            let at = |x: &&(AtomId, [&str; 3])| x.1[0] == "at" && x.1[1] == *o;
            let Some(&(from, _)) = pairs
                .iter()
                .filter(at)
                .find(|(a, _)| init.binary_search(a).is_ok())
            else {
                continue;
            };
            let to: Vec<AtomId> = pairs
                .iter()
                .filter(at)
                .map(|(a, _)| *a)
                .filter(|a| init.binary_search(a).is_err())
                .collect();
            if let Some(q) = rng.pick(&to) {
                out.push((from, q));
            }
        }
        out
    };
    let mut pool = moves_of(&vehicles);
    let mut extra = moves_of(&packages);
    let mut mods: Vec<Modification> = Vec::new();
    let mut add_moves = |pool: &mut Vec<(AtomId, AtomId)>, mods: &mut Vec<Modification>| {
        // Each move for the robot and for both, in an order drawn from the seed.
        let mut options: Vec<((AtomId, AtomId), Target)> = pool
            .iter()
            .flat_map(|&m| [(m, Target::Robot), (m, Target::Both)])
            .collect();
        while !options.is_empty() && mods.len() < n {
            let ((from, to), target) = options.swap_remove(rng.below(options.len()));
            let w = words(to as usize);
            mods.push(Modification {
                name: format!(
                    "move {} to {} ({})",
                    w.get(1).copied().unwrap_or("?"),
                    w.get(2).copied().unwrap_or("?"),
                    target.name()
                ),
                cost: 1 + rng.below(2) as u64,
                add: vec![to],
                remove: vec![from],
                target,
                ..Default::default()
            });
        }
        pool.clear();
    };
    add_moves(&mut pool, &mut mods);
    add_moves(&mut extra, &mut mods);
    if mods.len() < *MOVES.start() {
        return Err(Diagnostic::plain(format!(
            "{}: only {} moves of vehicles and packages (`(at X p)` with something `(in _ X)`); \
             the toggle benchmark needs at least {}",
            problem.display(),
            mods.len(),
            MOVES.start()
        ))
        .into());
    }
    pair.set_modifications(mods);
    pair.default_modifications = false;
    pair.name = format!(
        "{}/moves-s{seed}",
        problem
            .file_stem()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned())
    );
    Ok(pair)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_init_section_is_replaced_and_the_rest_kept() {
        let text = "(define (problem p) (:domain d)\n (:INIT (a) (b x)) (:goal (a)))";
        let out = replace_init(text, &["(c)", "(d y)"]);
        assert_eq!(
            out.as_deref(),
            Some("(define (problem p) (:domain d)\n (:INIT\n    (c)\n    (d y)\n  ) (:goal (a)))")
        );
        assert_eq!(replace_init("(define (problem p))", &[]), None);
    }

    #[test]
    fn splitmix_is_fixed() {
        let mut r = SplitMix(1);
        let first: Vec<u64> = (0..2).map(|_| r.next()).collect();
        let mut again = SplitMix(1);
        assert_eq!(first, vec![again.next(), again.next()]);
    }
}
