//! The model pair: two models grounded together, with the candidate modifications of the
//! design problem (SPEC §3), loaded from a `pair.toml` manifest or from four file paths.

use crate::diag::{Diagnostic, Diagnostics, Source, Span};
use crate::ground::{self, AtomId, Grounding, Side, Universe};
use crate::pddl::{self, AtomExpr, Domain, Problem};
use serde::Deserialize;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
    pub fn parse(s: &str) -> Option<Limit> {
        if s == "any" {
            Some(Limit::Any)
        } else {
            s.parse().ok().map(Limit::AtMost)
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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestToml {
    name: Option<String>,
    description: Option<String>,
    robot: RobotToml,
    human: HumanToml,
    #[serde(default)]
    modification: Vec<ModToml>,
    search: Option<SearchToml>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotToml {
    domain: toml::Spanned<String>,
    problem: toml::Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HumanToml {
    domain: Option<toml::Spanned<String>>,
    problem: toml::Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModToml {
    name: toml::Spanned<String>,
    description: Option<String>,
    cost: Option<u64>,
    #[serde(default)]
    add: Vec<toml::Spanned<String>>,
    #[serde(default)]
    remove: Vec<toml::Spanned<String>>,
    target: Option<toml::Spanned<String>>,
    #[serde(default)]
    disable: Vec<toml::Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SearchToml {
    max_lower: Option<toml::Spanned<toml::Value>>,
    max_upper: Option<toml::Spanned<toml::Value>>,
}

fn span_of<T>(s: &toml::Spanned<T>) -> Span {
    let r = s.span();
    Span::new(r.start, r.end)
}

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

/// A modification as written, before its atoms are resolved.
struct ModSpec {
    name: String,
    description: Option<String>,
    cost: u64,
    add: Vec<(Arc<Source>, AtomExpr)>,
    remove: Vec<(Arc<Source>, AtomExpr)>,
    target: Target,
    /// Action names, with where the manifest writes them.
    disable: Vec<(Arc<Source>, Span, String)>,
}

/// What a manifest says, before the PDDL is read.
struct Manifest {
    name: Option<String>,
    description: Option<String>,
    files: PairFiles,
    /// Where the manifest names each file, for errors about the file itself.
    file_spans: Vec<(PathBuf, Span)>,
    mods: Vec<ModSpec>,
    max_lower: Option<Limit>,
    max_upper: Option<Limit>,
}

fn limit_of(
    src: &Arc<Source>,
    v: &Option<toml::Spanned<toml::Value>>,
    errs: &mut Diagnostics,
) -> Option<Limit> {
    let v = v.as_ref()?;
    let parsed = match v.get_ref() {
        toml::Value::Integer(n) if *n >= 0 => Some(Limit::AtMost(*n as usize)),
        toml::Value::String(s) if s == "any" => Some(Limit::Any),
        _ => None,
    };
    if parsed.is_none() {
        errs.push(
            Diagnostic::at(
                src,
                span_of(v),
                "expected a non-negative integer or \"any\"",
            )
            .label("limit"),
        );
    }
    parsed
}

/// Parse one ground atom written as a TOML string, with spans pointing into the manifest.
fn atom_in_manifest(
    src: &Arc<Source>,
    s: &toml::Spanned<String>,
    errs: &mut Diagnostics,
) -> Option<AtomExpr> {
    let outer = span_of(s);
    // The string's text starts after its opening quote.
    let base = outer.start as usize + 1;
    let inner = Source::new(
        src.path.clone(),
        format!("{}{}", " ".repeat(base), s.get_ref()),
    );
    let (items, read_errs) = pddl::sexp::read(&inner);
    let fix = |mut d: Diagnostic| {
        if let Some((_, sp)) = d.location.take() {
            d.location = Some((src.clone(), sp));
        }
        d
    };
    if !read_errs.is_empty() {
        for e in read_errs {
            errs.push(fix(e));
        }
        return None;
    }
    match items.as_slice() {
        [pddl::sexp::Sexp::List(l, span)] if !l.is_empty() => {
            let pred = l[0].as_atom().filter(|p| !p.starts_with('?'))?;
            let mut args = Vec::new();
            for a in &l[1..] {
                match a.as_atom() {
                    Some(n) if !n.starts_with('?') => args.push(pddl::Term::Const(pddl::Name {
                        name: n.to_string(),
                        span: a.span(),
                    })),
                    _ => {
                        errs.push(
                            Diagnostic::at(src, a.span(), "expected an object name")
                                .label("ground atoms name objects"),
                        );
                        return None;
                    }
                }
            }
            Some(AtomExpr {
                predicate: pddl::Name {
                    name: pred.to_string(),
                    span: l[0].span(),
                },
                args,
                span: *span,
            })
        }
        _ => {
            errs.push(
                Diagnostic::at(
                    src,
                    outer,
                    format!(
                        "expected one ground atom like \"(available hose)\", found \"{}\"",
                        s.get_ref()
                    ),
                )
                .label("atom"),
            );
            None
        }
    }
}

fn read_manifest(src: &Arc<Source>) -> Result<Manifest, Diagnostics> {
    let m: ManifestToml = toml::from_str(&src.text).map_err(|e| {
        let span = e
            .span()
            .map_or(Span::default(), |r| Span::new(r.start, r.end));
        Diagnostics::from(
            Diagnostic::at(src, span, format!("invalid manifest: {}", e.message())).label("here"),
        )
    })?;
    let dir = src.path.parent().map(Path::to_path_buf).unwrap_or_default();
    let rel = |s: &toml::Spanned<String>| dir.join(s.get_ref());
    let mut errs = Diagnostics::default();
    let files = PairFiles {
        manifest: Some(src.path.clone()),
        robot_domain: rel(&m.robot.domain),
        robot_problem: rel(&m.robot.problem),
        human_domain: m.human.domain.as_ref().map(rel),
        human_problem: rel(&m.human.problem),
    };
    let mut file_spans = vec![
        (rel(&m.robot.domain), span_of(&m.robot.domain)),
        (rel(&m.robot.problem), span_of(&m.robot.problem)),
        (rel(&m.human.problem), span_of(&m.human.problem)),
    ];
    if let Some(d) = &m.human.domain {
        file_spans.push((rel(d), span_of(d)));
    }
    let mut mods = Vec::new();
    let mut names = BTreeSet::new();
    for md in &m.modification {
        if !names.insert(md.name.get_ref().clone()) {
            errs.push(
                Diagnostic::at(
                    src,
                    span_of(&md.name),
                    format!("a second modification named `{}`", md.name.get_ref()),
                )
                .label("names must be unique"),
            );
        }
        let target = match &md.target {
            None => Target::Both,
            Some(t) => Target::parse(t.get_ref()).unwrap_or_else(|| {
                errs.push(
                    Diagnostic::at(
                        src,
                        span_of(t),
                        format!("unknown target \"{}\"", t.get_ref()),
                    )
                    .label("expected \"both\", \"robot\" or \"human\""),
                );
                Target::Both
            }),
        };
        let add = md
            .add
            .iter()
            .filter_map(|a| atom_in_manifest(src, a, &mut errs))
            .map(|a| (src.clone(), a))
            .collect();
        let remove = md
            .remove
            .iter()
            .filter_map(|a| atom_in_manifest(src, a, &mut errs))
            .map(|a| (src.clone(), a))
            .collect();
        let disable = md
            .disable
            .iter()
            .map(|d| (src.clone(), span_of(d), d.get_ref().trim().to_string()))
            .collect();
        mods.push(ModSpec {
            name: md.name.get_ref().clone(),
            description: md.description.clone(),
            cost: md.cost.unwrap_or(1),
            add,
            remove,
            target,
            disable,
        });
    }
    let (mut max_lower, mut max_upper) = (None, None);
    if let Some(s) = &m.search {
        max_lower = limit_of(src, &s.max_lower, &mut errs);
        max_upper = limit_of(src, &s.max_upper, &mut errs);
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    Ok(Manifest {
        name: m.name,
        description: m.description,
        files,
        file_spans,
        mods,
        max_lower,
        max_upper,
    })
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
    build(
        name,
        m.description,
        m.files,
        m.mods,
        m.max_lower,
        m.max_upper,
        &named,
    )
}

/// Load a pair from its files directly; the modifications are the defaults of SPEC §3.
pub fn load_files(files: PairFiles, fs: &dyn FileSource) -> Result<Pair, Diagnostics> {
    let name = files
        .robot_problem
        .file_stem()
        .map_or("pair".into(), |n| n.to_string_lossy().into_owned());
    build(name, None, files, Vec::new(), None, None, fs)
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

fn build(
    name: String,
    description: Option<String>,
    files: PairFiles,
    mods: Vec<ModSpec>,
    max_lower: Option<Limit>,
    max_upper: Option<Limit>,
    fs: &dyn FileSource,
) -> Result<Pair, Diagnostics> {
    let (domains, problems) = parse_pddl(fs, &files)?;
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
    for (m, (a, r)) in mods.iter().zip(&resolved) {
        let mut disabled: [Vec<u32>; 2] = Default::default();
        for (src, span, name) in &m.disable {
            let mut matched = false;
            for side in [Side::Robot, Side::Human] {
                if !m.target.applies_to(side) {
                    continue;
                }
                let hits = actions_named(grounding.model(side), name);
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
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    let default_modifications = modifications.is_empty();
    if default_modifications {
        modifications = default_candidates(&grounding);
    }
    Ok(Pair {
        name,
        description,
        files,
        grounding,
        domains,
        problems,
        modifications,
        default_modifications,
        max_lower,
        max_upper,
    })
}

/// SPEC §3: for each atom in `I^R Δ I^H`, "add it to both" and "remove it from both".
pub fn default_candidates(g: &Grounding) -> Vec<Modification> {
    let (r, h) = (&g.models[0].init, &g.models[1].init);
    let mut diff: Vec<AtomId> = r
        .iter()
        .filter(|a| !h.contains(a))
        .chain(h.iter().filter(|a| !r.contains(a)))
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

/// The paper's candidates (its benchmark README): add to the human's initial state each atom
/// of the robot's that the human lacks.
pub fn restore_human_candidates(g: &Grounding) -> Vec<Modification> {
    let (r, h) = (&g.models[0].init, &g.models[1].init);
    r.iter()
        .filter(|a| !h.contains(a))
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
            .map(|&i| self.modifications[i as usize].name.clone())
            .collect();
        v.sort();
        v
    }

    pub fn design_cost(&self, d: &Design) -> u64 {
        d.ids()
            .iter()
            .map(|&i| self.modifications[i as usize].cost)
            .sum()
    }

    /// Replace the candidate modifications (e.g. with [`restore_human_candidates`]).
    pub fn set_modifications(&mut self, mods: Vec<Modification>) {
        self.modifications = mods;
    }
}

/// The ground actions of `model` that `name` names: every instance of a schema (`spray`), or
/// one ground action (`(spray garden-hose seedlings)`); letter case does not matter.
fn actions_named(model: &ground::GroundModel, name: &str) -> Vec<u32> {
    let want = name
        .to_lowercase()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let ground = want.starts_with('(');
    model
        .actions
        .iter()
        .enumerate()
        .filter(|(_, a)| {
            let n = a.name.to_lowercase();
            if ground {
                n == want
            } else {
                let schema = n.trim_start_matches('(');
                let schema = schema.split([' ', ')']).next().unwrap_or("");
                schema == want
            }
        })
        .map(|(i, _)| i as u32)
        .collect()
}
