//! `w`: write the current pair back as a `pair.toml` the CLI accepts, with every candidate
//! (those added in the explorer included) and the current design in its header comment (the
//! manifest format has no key for a design; the comment also gives the `gsd bounds` command
//! that applies it).
//!
//! Over an existing manifest the document is edited, not regenerated
//! ([`crate::pair::edit`]): comments, key order and formatting stay, and the prompt that asks
//! before replacing it says what changes. Folders are never created: a missing one is an
//! error. Writes are atomic: the text goes to a temporary file in the same folder, is synced,
//! and is renamed over the target, so a crash never leaves half a manifest.

use super::app::App;
use super::source::{EMBEDDED_FILES, PairSource};
use super::watch::absolute;
use crate::pair::edit::{self, Header};
use crate::pair::{ManifestOut, ModificationOut};
use std::io::Write;
use std::path::{Path, PathBuf};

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

/// The folder a manifest at `out` is in (`.` for a bare file name).
fn folder_of(out: &Path) -> PathBuf {
    match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The manifest the current state amounts to, with paths as a manifest at `out` names them.
fn manifest_out(app: &App, out: &Path) -> ManifestOut {
    let pair = app.pair();
    let embedded = app.source.is_embedded();
    let out_dir = folder_of(out);
    let r = |p: &Path| reference(p, &out_dir, embedded);
    let files = &pair.files;
    let human_domain = match &files.human_domain {
        Some(d) if d != &files.robot_domain => Some(r(d)),
        _ => None,
    };
    let table = &pair.grounding.table;
    let atoms =
        |v: &[u32]| -> Vec<String> { v.iter().map(|&a| table.name(a).to_string()).collect() };
    let modifications = if pair.default_modifications && app.extras().is_empty() {
        Vec::new()
    } else {
        pair.modifications
            .iter()
            .map(|m| ModificationOut {
                name: m.name.clone(),
                description: m.description.clone(),
                cost: m.cost,
                add: atoms(&m.add),
                remove: atoms(&m.remove),
                target: m.target,
                disable: m.disable.clone(),
            })
            .collect()
    };
    ManifestOut {
        name: pair.name.clone(),
        description: pair.description.clone(),
        robot_domain: r(&files.robot_domain),
        robot_problem: r(&files.robot_problem),
        human_domain,
        human_problem: r(&files.human_problem),
        modifications,
        max_lower: pair.max_lower,
        max_upper: pair.max_upper,
    }
}

/// The header comment: the design when written, and the command that checks it.
fn header(app: &App, out: &Path) -> Header {
    let names = app.design_names();
    if names.is_empty() {
        return Header {
            lines: vec!["# Design when written: none.".into()],
            design: "none".into(),
        };
    }
    let bounds = app
        .bounds()
        .and_then(|b| Some((b.lower_value()?, b.upper_value()?)))
        .map_or(String::new(), |(l, u)| format!(": MnGD {l}, MxGD {u}"));
    let design = format!(
        "{} (cost {})",
        names.join(", "),
        app.pair().design_cost(app.design())
    );
    let args: Vec<String> = names
        .iter()
        .map(|n| format!("--apply '{}'", n.replace('\'', "'\\''")))
        .collect();
    Header {
        lines: vec![
            format!("# Design when written: {design}{bounds}."),
            format!(
                "# Check it: gsd bounds {} {}",
                out.display(),
                args.join(" ")
            ),
        ],
        design,
    }
}

/// The manifest's text for the current state, as written to `out`: the existing file there
/// edited, or a fresh document; and what the write changes in an existing file.
pub fn render(app: &App, out: &Path) -> Result<edit::Edited, String> {
    let existing = match std::fs::read_to_string(out) {
        Ok(text) => Some(text),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(format!("cannot read {}: {e}", out.display())),
    };
    let out_dir = folder_of(out);
    // As the loader names a manifest without a `name` key.
    let default_name = out
        .parent()
        .and_then(|p| p.file_name())
        .map_or("pair".into(), |n| n.to_string_lossy().into_owned());
    let same_path = |old: &str, new: &str| {
        old == new || {
            let (a, b) = (out_dir.join(old), out_dir.join(new));
            matches!((a.canonicalize(), b.canonicalize()), (Ok(a), Ok(b)) if a == b)
        }
    };
    edit::write(
        existing.as_deref(),
        &manifest_out(app, out),
        &header(app, out),
        &default_name,
        &same_path,
    )
    .map_err(|e| format!("cannot write {}: {e}", out.display()))
}

/// What `w` writes: every file with its text (the manifest, and for the bundled sample its
/// PDDL files too), and for a manifest that exists, what the write changes in it.
pub struct Planned {
    pub files: Vec<(PathBuf, String)>,
    /// E.g. "adds 1 modification (fix-a) and records the design fix-a (cost 1) in its
    /// header comment"; `None` when the manifest does not exist yet.
    pub changes: Option<String>,
}

/// Every file `w` writes, checked: the folder must exist (`w` creates none).
pub fn files_for(app: &App, out: &Path) -> Result<Planned, String> {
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
    let dir = folder_of(out);
    if !dir.is_dir() {
        return Err(format!(
            "the folder {} does not exist: w creates no folders (make it first, or name another path)",
            dir.display()
        ));
    }
    let edited = render(app, out)?;
    let changes = out.exists().then(|| edit::describe(&edited.changes));
    let mut files = vec![(out.to_path_buf(), edited.text)];
    if app.source.is_embedded() {
        for (name, text) in EMBEDDED_FILES.iter().filter(|(n, _)| *n != "pair.toml") {
            files.push((dir.join(name), (*text).to_string()));
        }
    }
    Ok(Planned { files, changes })
}

/// Write `text` to `path` atomically: a temporary file in the same folder, synced, renamed.
/// The folder must exist.
pub fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    let dir = folder_of(path);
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
