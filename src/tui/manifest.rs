//! `w`: write the current pair back as a `pair.toml` the CLI accepts, with every candidate
//! (those added in the explorer included) and the current design in its header comment (the
//! manifest format has no key for a design; the comment also gives the `gsd bounds` command
//! that applies it).
//!
//! Writes are atomic: the text goes to a temporary file in the same folder, is synced, and is
//! renamed over the target, so a crash never leaves half a manifest. The caller asks before
//! replacing an existing file.

use super::app::App;
use super::source::{EMBEDDED_FILES, PairSource};
use super::watch::absolute;
use crate::pair::Limit;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Serialize)]
struct ManifestOut {
    name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    description: Option<String>,
    robot: RobotOut,
    human: HumanOut,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    modification: Vec<ModOut>,
    #[serde(skip_serializing_if = "Option::is_none")]
    search: Option<SearchOut>,
}

#[derive(Serialize)]
struct RobotOut {
    domain: String,
    problem: String,
}

#[derive(Serialize)]
struct HumanOut {
    #[serde(skip_serializing_if = "Option::is_none")]
    domain: Option<String>,
    problem: String,
}

#[derive(Serialize)]
struct ModOut {
    name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    description: Option<String>,
    cost: u64,
    add: Vec<String>,
    remove: Vec<String>,
    target: &'static str,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    disable: Vec<String>,
}

#[derive(Serialize)]
struct SearchOut {
    #[serde(skip_serializing_if = "Option::is_none")]
    max_lower: Option<LimitOut>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_upper: Option<LimitOut>,
}

#[derive(Serialize)]
#[serde(untagged)]
enum LimitOut {
    AtMost(u64),
    Any(&'static str),
}

fn limit(l: Option<Limit>) -> Option<LimitOut> {
    l.map(|l| match l {
        Limit::AtMost(k) => LimitOut::AtMost(k as u64),
        Limit::Any => LimitOut::Any("any"),
    })
}

/// Where `w` proposes to write.
pub fn default_path(source: &PairSource) -> PathBuf {
    match source {
        PairSource::Embedded => PathBuf::from("greenhouse").join("pair.toml"),
        PairSource::Manifest(p) if p.is_dir() => p.join("pair.toml"),
        PairSource::Manifest(p) => p.clone(),
        PairSource::Files(f, _) => f
            .robot_problem
            .parent()
            .unwrap_or(Path::new("."))
            .join("pair.toml"),
    }
}

/// A pair file as the manifest at `out_dir` must name it.
fn reference(file: &Path, out_dir: &Path, embedded: bool) -> String {
    if embedded {
        return file
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    }
    let abs = absolute(file);
    match out_dir.canonicalize() {
        Ok(dir) => match abs.strip_prefix(&dir) {
            Ok(rel) => rel.display().to_string(),
            Err(_) => abs.display().to_string(),
        },
        Err(_) => abs.display().to_string(),
    }
}

/// The manifest's text for the current state, as written to `out`.
pub fn render(app: &App, out: &Path) -> Result<String, String> {
    let pair = app.pair();
    let embedded = app.source.is_embedded();
    let out_dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let r = |p: &Path| reference(p, &out_dir, embedded);
    let files = &pair.files;
    let human_domain = match &files.human_domain {
        Some(d) if d != &files.robot_domain => Some(r(d)),
        _ => None,
    };
    let table = &pair.grounding.table;
    let atoms =
        |v: &[u32]| -> Vec<String> { v.iter().map(|&a| table.name(a).to_string()).collect() };
    let modification = if pair.default_modifications && app.extras().is_empty() {
        Vec::new()
    } else {
        pair.modifications
            .iter()
            .map(|m| ModOut {
                name: m.name.clone(),
                description: m.description.clone(),
                cost: m.cost,
                add: atoms(&m.add),
                remove: atoms(&m.remove),
                target: m.target.name(),
                disable: m.disable.clone(),
            })
            .collect()
    };
    let search = (pair.max_lower.is_some() || pair.max_upper.is_some()).then(|| SearchOut {
        max_lower: limit(pair.max_lower),
        max_upper: limit(pair.max_upper),
    });
    let body = ManifestOut {
        name: pair.name.clone(),
        description: pair.description.clone(),
        robot: RobotOut {
            domain: r(&files.robot_domain),
            problem: r(&files.robot_problem),
        },
        human: HumanOut {
            domain: human_domain,
            problem: r(&files.human_problem),
        },
        modification,
        search,
    };
    let toml = toml::to_string(&body).map_err(|e| format!("cannot write the manifest: {e}"))?;
    let names = app.design_names();
    let mut head = String::from("# Written by the gsd explorer.\n");
    if names.is_empty() {
        head.push_str("# Design when written: none.\n");
    } else {
        let bounds = app
            .bounds()
            .and_then(|b| Some((b.lower_value()?, b.upper_value()?)))
            .map_or(String::new(), |(l, u)| format!(": MnGD {l}, MxGD {u}"));
        head.push_str(&format!(
            "# Design when written: {} (cost {}){bounds}.\n",
            names.join(", "),
            pair.design_cost(app.design())
        ));
        let args: Vec<String> = names
            .iter()
            .map(|n| format!("--apply '{}'", n.replace('\'', "'\\''")))
            .collect();
        head.push_str(&format!(
            "# Check it: gsd bounds {} {}\n",
            out.display(),
            args.join(" ")
        ));
    }
    Ok(format!("{head}\n{toml}"))
}

/// Every file `w` writes: the manifest, and for the bundled sample its PDDL files too.
pub fn files_for(app: &App, out: &Path) -> Result<Vec<(PathBuf, String)>, String> {
    if out.as_os_str().is_empty() {
        return Err("give a file name".into());
    }
    if out.is_dir() {
        return Err(format!(
            "{} is a folder: name the manifest file (e.g. {}/pair.toml)",
            out.display(),
            out.display()
        ));
    }
    let mut v = vec![(out.to_path_buf(), render(app, out)?)];
    if app.source.is_embedded() {
        let dir = out.parent().unwrap_or(Path::new(""));
        for (name, text) in EMBEDDED_FILES.iter().filter(|(n, _)| *n != "pair.toml") {
            v.push((dir.join(name), (*text).to_string()));
        }
    }
    Ok(v)
}

/// Write `text` to `path` atomically: a temporary file in the same folder, synced, renamed.
pub fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir)?;
    let name = path
        .file_name()
        .map_or_else(|| "manifest".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.gsd-{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .open(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
