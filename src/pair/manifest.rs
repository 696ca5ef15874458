//! The `pair.toml` schema in one place: reading it with spans for errors, and writing it.

use super::candidates::Target;
use super::{Limit, PairFiles};
use crate::diag::{Diagnostic, Diagnostics, Source, Span};
use crate::pddl::{self, AtomExpr};
use serde::Deserialize;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
    cost: Option<toml::Spanned<u64>>,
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
    max_lower: Option<toml::Spanned<LimitValue>>,
    max_upper: Option<toml::Spanned<LimitValue>>,
}

fn span_of<T>(s: &toml::Spanned<T>) -> Span {
    let r = s.span();
    Span::new(r.start, r.end)
}

/// A modification as written, before its atoms are resolved.
pub(super) struct ModSpec {
    pub(super) name: String,
    pub(super) description: Option<String>,
    pub(super) cost: u64,
    pub(super) add: Vec<(Arc<Source>, AtomExpr)>,
    pub(super) remove: Vec<(Arc<Source>, AtomExpr)>,
    pub(super) target: Target,
    /// Action names, with where the manifest writes them.
    pub(super) disable: Vec<(Arc<Source>, Span, String)>,
}

/// What a manifest says, before the PDDL is read.
pub(super) struct Manifest {
    pub(super) name: Option<String>,
    pub(super) description: Option<String>,
    pub(super) files: PairFiles,
    /// Where the manifest names each file, for errors about the file itself.
    pub(super) file_spans: Vec<(PathBuf, Span)>,
    pub(super) mods: Vec<ModSpec>,
    pub(super) max_lower: Option<Limit>,
    pub(super) max_upper: Option<Limit>,
}

fn limit_of(
    src: &Arc<Source>,
    key: &str,
    v: &Option<toml::Spanned<LimitValue>>,
    errs: &mut Diagnostics,
) -> Option<Limit> {
    let v = v.as_ref()?;
    match v.get_ref() {
        LimitValue::Valid(l) => Some(*l),
        LimitValue::Invalid(found) => {
            errs.push(
                Diagnostic::at(
                    src,
                    span_of(v),
                    format!("{key} must be {}, found {found}", Limit::ACCEPTED),
                )
                .label("limit"),
            );
            None
        }
    }
}

/// Parse one ground atom written as a TOML string, with spans pointing into the manifest.
fn atom_in_manifest(
    src: &Arc<Source>,
    s: &toml::Spanned<String>,
    errs: &mut Diagnostics,
) -> Option<AtomExpr> {
    let outer = span_of(s);
    // The string's text starts after its opening quote. Reading the string alone and moving
    // its spans keeps this linear in the manifest's size (padding it to its place in the
    // manifest made loading quadratic: 10,000 candidates took seconds).
    let base = outer.start.saturating_add(1);
    let at = |sp: Span| Span {
        start: sp.start.saturating_add(base),
        end: sp.end.saturating_add(base),
    };
    let inner = Source::new(src.path.clone(), s.get_ref().clone());
    let (items, read_errs) = pddl::sexp::read(&inner);
    if !read_errs.is_empty() {
        for mut e in read_errs {
            if let Some((_, sp)) = e.location.take() {
                e.location = Some((src.clone(), at(sp)));
            }
            errs.push(e);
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
                        span: at(a.span()),
                    })),
                    _ => {
                        errs.push(
                            Diagnostic::at(src, at(a.span()), "expected an object name")
                                .label("ground atoms name objects"),
                        );
                        return None;
                    }
                }
            }
            Some(AtomExpr {
                predicate: pddl::Name {
                    name: pred.to_string(),
                    span: at(l[0].span()),
                },
                args,
                span: at(*span),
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

pub(super) fn read_manifest(src: &Arc<Source>) -> Result<Manifest, Diagnostics> {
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
    // SPEC §9: the costs of all candidates must add up within a u64, so that no design's
    // cost (a sum of some of them) can wrap around.
    let mut total_cost: Option<u64> = Some(0);
    for md in &m.modification {
        let cost = md.cost.as_ref().map_or(1, |c| *c.get_ref());
        let before = total_cost;
        total_cost = total_cost.and_then(|t| t.checked_add(cost));
        if let (Some(sum), None) = (before, total_cost) {
            let mut d = match &md.cost {
                Some(c) => Diagnostic::at(src, span_of(c), "the candidates' costs add up past the largest total cost (2^64 - 1)")
                    .label("this cost takes the total past the largest cost gsd can add up"),
                None => Diagnostic::at(src, span_of(&md.name), "the candidates' costs add up past the largest total cost (2^64 - 1)")
                    .label("this candidate's cost (1) takes the total past the largest cost gsd can add up"),
            };
            d = d.help(format!(
                "the costs before this one add up to {sum}; all costs together must be at most {} (u64)",
                u64::MAX
            ));
            errs.push(d);
        }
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
            cost,
            add,
            remove,
            target,
            disable,
        });
    }
    let (mut max_lower, mut max_upper) = (None, None);
    if let Some(s) = &m.search {
        max_lower = limit_of(src, "max_lower", &s.max_lower, &mut errs);
        max_upper = limit_of(src, "max_upper", &s.max_upper, &mut errs);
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

/// A `[search]` limit as written: valid, or what was found instead (reported at its line
/// by [`limit_of`], so a huge number says what is accepted rather than failing the parse).
pub(super) enum LimitValue {
    Valid(Limit),
    Invalid(String),
}

impl<'de> Deserialize<'de> for LimitValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = LimitValue;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(Limit::ACCEPTED)
            }
            fn visit_u64<E: serde::de::Error>(self, n: u64) -> Result<LimitValue, E> {
                Ok(match usize::try_from(n) {
                    Ok(k) => LimitValue::Valid(Limit::AtMost(k)),
                    Err(_) => LimitValue::Invalid(n.to_string()),
                })
            }
            fn visit_i64<E: serde::de::Error>(self, n: i64) -> Result<LimitValue, E> {
                match u64::try_from(n) {
                    Ok(n) => self.visit_u64(n),
                    Err(_) => Ok(LimitValue::Invalid(n.to_string())),
                }
            }
            fn visit_i128<E: serde::de::Error>(self, n: i128) -> Result<LimitValue, E> {
                match u64::try_from(n) {
                    Ok(n) => self.visit_u64(n),
                    Err(_) => Ok(LimitValue::Invalid(n.to_string())),
                }
            }
            fn visit_u128<E: serde::de::Error>(self, n: u128) -> Result<LimitValue, E> {
                match u64::try_from(n) {
                    Ok(n) => self.visit_u64(n),
                    Err(_) => Ok(LimitValue::Invalid(n.to_string())),
                }
            }
            fn visit_f64<E: serde::de::Error>(self, n: f64) -> Result<LimitValue, E> {
                Ok(LimitValue::Invalid(n.to_string()))
            }
            fn visit_bool<E: serde::de::Error>(self, b: bool) -> Result<LimitValue, E> {
                Ok(LimitValue::Invalid(b.to_string()))
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<LimitValue, E> {
                Ok(match s {
                    "any" => LimitValue::Valid(Limit::Any),
                    _ => LimitValue::Invalid(format!("{s:?}")),
                })
            }
        }
        d.deserialize_any(V)
    }
}

/// A manifest to write, with the keys of [`ManifestToml`] and paths as the manifest names
/// them (relative to its folder where possible). [`super::edit::write`] turns it into text,
/// editing an existing document rather than regenerating it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ManifestOut {
    pub name: String,
    pub description: Option<String>,
    pub robot_domain: String,
    pub robot_problem: String,
    /// `None`: the human's domain is the robot's.
    pub human_domain: Option<String>,
    pub human_problem: String,
    pub modifications: Vec<ModificationOut>,
    pub max_lower: Option<Limit>,
    pub max_upper: Option<Limit>,
}

/// One `[[modification]]` to write, with its atoms as PDDL text.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ModificationOut {
    pub name: String,
    pub description: Option<String>,
    pub cost: u64,
    pub add: Vec<String>,
    pub remove: Vec<String>,
    pub target: Target,
    pub disable: Vec<String>,
}
