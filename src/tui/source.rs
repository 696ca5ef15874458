//! Where the explorer's pair comes from, and how it is (re)loaded.
//!
//! The bundled greenhouse sample is compiled into the binary so `gsd` works from any folder;
//! a pair on disk is re-read on every reload through a [`Recording`] file source, so the
//! explorer knows the exact text of every file it loaded and can skip a reload whose content
//! did not change (editors often touch a file without changing it).

use crate::diag::{Diagnostic, Diagnostics, Source};
use crate::pair::{self, Disk, FileSource, Pair, PairFiles};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The folder name the embedded sample pretends to live in.
pub const EMBEDDED_ROOT: &str = "<embedded>/greenhouse";

/// The bundled sample: file name and text.
pub const EMBEDDED_FILES: [(&str, &str); 5] = [
    (
        "pair.toml",
        include_str!("../../samples/greenhouse/pair.toml"),
    ),
    (
        "domain.pddl",
        include_str!("../../samples/greenhouse/domain.pddl"),
    ),
    (
        "robot.pddl",
        include_str!("../../samples/greenhouse/robot.pddl"),
    ),
    (
        "human-domain.pddl",
        include_str!("../../samples/greenhouse/human-domain.pddl"),
    ),
    (
        "human.pddl",
        include_str!("../../samples/greenhouse/human.pddl"),
    ),
];

/// Serves the embedded greenhouse sample from memory.
pub struct Embedded;

impl FileSource for Embedded {
    fn read(&self, path: &Path) -> Result<Arc<Source>, Diagnostic> {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        EMBEDDED_FILES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, text)| Source::new(path, *text))
            .ok_or_else(|| {
                Diagnostic::plain(format!(
                    "the embedded sample has no file `{}`",
                    path.display()
                ))
            })
    }
}

/// The text of every file a load read, by path (`None`: the file could not be read).
pub type Snapshot = BTreeMap<PathBuf, Option<String>>;

/// Reads from disk and remembers what it read.
#[derive(Default)]
pub struct Recording {
    seen: RefCell<Snapshot>,
}

impl FileSource for Recording {
    fn read(&self, path: &Path) -> Result<Arc<Source>, Diagnostic> {
        let r = Disk.read(path);
        self.seen
            .borrow_mut()
            .insert(path.to_path_buf(), r.as_ref().ok().map(|s| s.text.clone()));
        r
    }
}

/// Which candidate modifications a pair without a manifest list uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Candidates {
    /// Whatever the loader gives (the manifest's, or the SPEC §3 defaults).
    AsLoaded,
    /// The paper's: restore to the human each atom of the robot's initial state it lacks.
    RestoreHuman,
}

/// Where the pair comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PairSource {
    /// The greenhouse sample compiled into the binary.
    Embedded,
    /// A `pair.toml`, or a folder holding one.
    Manifest(PathBuf),
    /// Four files without a manifest.
    Files(PairFiles, Candidates),
}

impl PairSource {
    /// The source a pair loaded elsewhere (e.g. by the CLI) would be reloaded from.
    pub fn of(pair: &Pair) -> PairSource {
        if pair
            .files
            .manifest
            .as_deref()
            .is_some_and(|m| m.starts_with(EMBEDDED_ROOT))
        {
            return PairSource::Embedded;
        }
        match &pair.files.manifest {
            Some(m) => PairSource::Manifest(m.clone()),
            None => {
                let restore = pair.default_modifications
                    && pair.modifications == pair::restore_human_candidates(&pair.grounding);
                let c = if restore {
                    Candidates::RestoreHuman
                } else {
                    Candidates::AsLoaded
                };
                PairSource::Files(pair.files.clone(), c)
            }
        }
    }

    pub fn is_embedded(&self) -> bool {
        matches!(self, PairSource::Embedded)
    }

    /// Load the pair, with the text of every file read.
    pub fn load(&self) -> (Result<Pair, Diagnostics>, Snapshot) {
        match self {
            PairSource::Embedded => {
                let path = Path::new(EMBEDDED_ROOT).join("pair.toml");
                (pair::load_manifest(&path, &Embedded), Snapshot::new())
            }
            PairSource::Manifest(p) => {
                let rec = Recording::default();
                let r = pair::load_manifest(p, &rec);
                (r, rec.seen.into_inner())
            }
            PairSource::Files(files, c) => {
                let rec = Recording::default();
                let r = pair::load_files(files.clone(), &rec).map(|mut p| {
                    if *c == Candidates::RestoreHuman && p.default_modifications {
                        let m = pair::restore_human_candidates(&p.grounding);
                        p.set_modifications(m);
                    }
                    p
                });
                (r, rec.seen.into_inner())
            }
        }
    }
}

/// The current text of the given files, to compare with the last load's [`Snapshot`].
pub fn read_all<'a>(paths: impl IntoIterator<Item = &'a PathBuf>) -> Snapshot {
    paths
        .into_iter()
        .map(|p| (p.clone(), std::fs::read_to_string(p).ok()))
        .collect()
}

/// A file path as shown to the user: relative to the pair's folder when it is inside it.
pub fn short_path(path: &Path, files: &PairFiles) -> String {
    let dir = files
        .manifest
        .as_deref()
        .and_then(Path::parent)
        .or_else(|| files.robot_domain.parent());
    match dir.and_then(|d| path.strip_prefix(d).ok()) {
        Some(rel) if !rel.as_os_str().is_empty() => rel.display().to_string(),
        _ => {
            // Outside the pair's folder: the file and its folder are enough to tell it.
            let parts: Vec<_> = path.components().collect();
            if parts.len() > 2 {
                let tail: PathBuf = parts[parts.len() - 2..].iter().collect();
                format!("…/{}", tail.display())
            } else {
                path.display().to_string()
            }
        }
    }
}
