//! Reading a pair's files and grounding the two models together with the candidates.

use super::candidates::{ActionNames, Modification, default_candidates};
use super::manifest::{ModSpec, read_manifest};
use super::{Limit, Pair, PairFiles};
use crate::diag::{Diagnostic, Diagnostics, Source, Span};
use crate::ground::{self, AtomId, Side, Universe};
use crate::pddl::{self, AtomExpr, Domain, Problem};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Reads a file for the loader: from disk, or from memory for the embedded sample.
pub trait FileSource {
    fn read(&self, path: &Path) -> Result<Arc<Source>, Diagnostic>;
}

/// The ordinary file system.
pub struct Disk;

impl FileSource for Disk {
    fn read(&self, path: &Path) -> Result<Arc<Source>, Diagnostic> {
        Source::read(path)
    }
}

/// Reads through another source; a file that cannot be read is reported at the manifest
/// line that names it.
struct NamedIn<'a> {
    inner: &'a dyn FileSource,
    manifest: Arc<Source>,
    spans: &'a [(PathBuf, Span)],
}

impl FileSource for NamedIn<'_> {
    fn read(&self, path: &Path) -> Result<Arc<Source>, Diagnostic> {
        self.inner
            .read(path)
            .map_err(|e| match self.spans.iter().find(|(p, _)| p == path) {
                Some((_, span)) => {
                    Diagnostic::at(&self.manifest, *span, e.message).label("named here")
                }
                None => e,
            })
    }
}

/// Load a pair from a manifest path, or a folder that holds `pair.toml`.
pub fn load_manifest(path: &Path, fs: &dyn FileSource) -> Result<Pair, Diagnostics> {
    load_manifest_with_progress(path, fs, &mut |_, _| {})
}

/// [`load_manifest`], telling `progress(done, total)` how far it is, for a large manifest.
/// `total` is twice the number of candidates (each is resolved against the models' objects,
/// then against the grounding); the calls start at `(0, total)` once the manifest and the
/// PDDL files are read, `done` only grows, and the last call is `(total, total)`. Grounding,
/// between the two halves, is not counted.
pub fn load_manifest_with_progress(
    path: &Path,
    fs: &dyn FileSource,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Pair, Diagnostics> {
    let path = if path.is_dir() {
        path.join("pair.toml")
    } else {
        path.to_path_buf()
    };
    let src = fs.read(&path)?;
    let m = read_manifest(&src)?;
    let name = m.name.clone().unwrap_or_else(|| {
        path.parent()
            .and_then(|p| p.file_name())
            .map_or("pair".into(), |n| n.to_string_lossy().into_owned())
    });
    let named = NamedIn {
        inner: fs,
        manifest: src.clone(),
        spans: &m.file_spans,
    };
    let about = About {
        name,
        description: m.description,
        max_lower: m.max_lower,
        max_upper: m.max_upper,
    };
    build(about, m.files, m.mods, &named, progress)
}

/// Load a pair from its files directly; the modifications are the defaults of SPEC §3.
pub fn load_files(files: PairFiles, fs: &dyn FileSource) -> Result<Pair, Diagnostics> {
    let name = files
        .robot_problem
        .file_stem()
        .map_or("pair".into(), |n| n.to_string_lossy().into_owned());
    let about = About {
        name,
        description: None,
        max_lower: None,
        max_upper: None,
    };
    build(about, files, Vec::new(), fs, &mut |_, _| {})
}

/// Both domains and both problems, robot first.
type Parsed = ([Arc<Domain>; 2], [Arc<Problem>; 2]);

fn parse_pddl(fs: &dyn FileSource, files: &PairFiles) -> Result<Parsed, Diagnostics> {
    let mut errs = Diagnostics::default();
    let mut domain = |p: &Path| -> Option<Arc<Domain>> {
        match fs
            .read(p)
            .map_err(Diagnostics::from)
            .and_then(|s| pddl::parse_domain(&s))
        {
            Ok(d) => Some(Arc::new(d)),
            Err(e) => {
                errs.0.extend(e.0);
                None
            }
        }
    };
    let rd = domain(&files.robot_domain);
    let hd = match &files.human_domain {
        Some(p) if p != &files.robot_domain => domain(p),
        _ => rd.clone(),
    };
    let mut problem = |p: &Path| -> Option<Arc<Problem>> {
        match fs
            .read(p)
            .map_err(Diagnostics::from)
            .and_then(|s| pddl::parse_problem(&s))
        {
            Ok(d) => Some(Arc::new(d)),
            Err(e) => {
                errs.0.extend(e.0);
                None
            }
        }
    };
    let rp = problem(&files.robot_problem);
    let hp = problem(&files.human_problem);
    match (rd, hd, rp, hp) {
        (Some(rd), Some(hd), Some(rp), Some(hp)) if errs.is_empty() => Ok(([rd, hd], [rp, hp])),
        _ => Err(errs),
    }
}

/// What a pair says about itself besides its files and candidates.
struct About {
    name: String,
    description: Option<String>,
    max_lower: Option<Limit>,
    max_upper: Option<Limit>,
}

fn build(
    about: About,
    files: PairFiles,
    mods: Vec<ModSpec>,
    fs: &dyn FileSource,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Pair, Diagnostics> {
    let (domains, problems) = parse_pddl(fs, &files)?;
    let total = 2 * mods.len();
    let mut done = 0;
    progress(done, total);
    let models = [(&*domains[0], &*problems[0]), (&*domains[1], &*problems[1])];
    let universe = Universe::build(models)?;
    let mut errs = Diagnostics::default();
    let mut resolved = Vec::new();
    for m in &mods {
        let mut res = |list: &[(Arc<Source>, AtomExpr)]| -> Vec<ground::GroundAtom> {
            list.iter()
                .filter_map(|(src, a)| match universe.resolve_in(a, src, None) {
                    Ok(g) => Some(g),
                    Err(e) => {
                        errs.push(e);
                        None
                    }
                })
                .collect()
        };
        let add = res(&m.add);
        let remove = res(&m.remove);
        resolved.push((add, remove));
        done += 1;
        progress(done, total);
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    let extra: Vec<ground::GroundAtom> = resolved
        .iter()
        .flat_map(|(a, r)| a.iter().chain(r))
        .cloned()
        .collect();
    let grounding = ground::ground(universe, models, &extra)?;
    let table = &grounding.table;
    let ids = |v: &[ground::GroundAtom]| -> Vec<AtomId> {
        let mut out: Vec<AtomId> = v.iter().filter_map(|a| table.id(a)).collect();
        out.sort_unstable();
        out.dedup();
        out
    };
    let mut errs = Diagnostics::default();
    let mut modifications: Vec<Modification> = Vec::new();
    let action_names = mods
        .iter()
        .any(|m| !m.disable.is_empty())
        .then(|| [Side::Robot, Side::Human].map(|s| ActionNames::new(grounding.model(s))));
    for (m, (a, r)) in mods.iter().zip(&resolved) {
        let mut disabled: [Vec<u32>; 2] = Default::default();
        for (src, span, name) in &m.disable {
            let mut matched = false;
            for side in [Side::Robot, Side::Human] {
                if !m.target.applies_to(side) {
                    continue;
                }
                let hits = action_names
                    .as_ref()
                    .map_or_else(Vec::new, |n| n[side.index()].named(name));
                matched |= !hits.is_empty();
                disabled[side.index()].extend(hits);
            }
            if !matched {
                errs.push(
                    Diagnostic::at(
                        src,
                        *span,
                        format!("`{name}` names no ground action of the model it targets"),
                    )
                    .label("no such action")
                    .help("write an action schema (`spray`) or a ground action (`(spray garden-hose seedlings)`)"),
                );
            }
        }
        for d in &mut disabled {
            d.sort_unstable();
            d.dedup();
        }
        modifications.push(Modification {
            name: m.name.clone(),
            description: m.description.clone(),
            cost: m.cost,
            add: ids(a),
            remove: ids(r),
            target: m.target,
            disable: m.disable.iter().map(|d| d.2.clone()).collect(),
            disabled,
        });
        done += 1;
        progress(done, total);
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    let default_modifications = modifications.is_empty();
    if default_modifications {
        modifications = default_candidates(&grounding);
    }
    Ok(Pair {
        name: about.name,
        description: about.description,
        files,
        grounding,
        domains,
        problems,
        modifications,
        default_modifications,
        max_lower: about.max_lower,
        max_upper: about.max_upper,
    })
}
