//! Watching the pair's files for saves.
//!
//! A watch on a file itself goes silent after the first atomic save (the editor writes a new
//! file and renames it over the old one, so the watched inode is gone), so this watches the
//! *parent folders* with `notify-debouncer-full` and keeps only events on the pair's files.
//! Events are forwarded into the explorer's one event queue; whether a reload is needed at all
//! is decided there, by comparing file contents.

use super::event::Event;
use notify_debouncer_full::notify::{RecommendedWatcher, RecursiveMode};
use notify_debouncer_full::{DebounceEventResult, Debouncer, RecommendedCache, new_debouncer};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::mpsc::Sender;
use std::time::Duration;

/// Saves closer together than this are reported as one.
const DEBOUNCE: Duration = Duration::from_millis(120);

/// The absolute form of a path whose file may not exist right now (mid-save): the parent
/// folder canonicalized, the file name kept.
pub fn absolute(path: &Path) -> PathBuf {
    let name = path.file_name().map(PathBuf::from).unwrap_or_default();
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    match parent.canonicalize() {
        Ok(dir) => dir.join(name),
        Err(_) => std::env::current_dir()
            .map(|d| d.join(path))
            .unwrap_or_else(|_| path.to_path_buf()),
    }
}

/// The watcher and the set of files it reports on.
pub struct Watcher {
    debouncer: Debouncer<RecommendedWatcher, RecommendedCache>,
    dirs: BTreeSet<PathBuf>,
    /// Absolute path -> the path as the pair names it.
    files: BTreeMap<PathBuf, PathBuf>,
}

impl Watcher {
    pub fn start(events: Sender<Event>) -> Result<Watcher, String> {
        let debouncer = new_debouncer(DEBOUNCE, None, move |r: DebounceEventResult| {
            let ev = match r {
                Ok(evs) => {
                    let paths: Vec<PathBuf> = evs
                        .iter()
                        .filter(|e| !e.kind.is_access())
                        .flat_map(|e| e.paths.iter().cloned())
                        .collect();
                    if paths.is_empty() {
                        return;
                    }
                    Event::Files(paths)
                }
                Err(errs) => Event::WatchError(
                    errs.iter()
                        .map(|e| e.to_string())
                        .collect::<Vec<_>>()
                        .join("; "),
                ),
            };
            let _ = events.send(ev);
        })
        .map_err(|e| format!("cannot watch files: {e}"))?;
        Ok(Watcher {
            debouncer,
            dirs: BTreeSet::new(),
            files: BTreeMap::new(),
        })
    }

    /// Watch exactly these files (their folders); folders no longer needed are dropped.
    pub fn set_files(&mut self, files: &[PathBuf]) -> Result<(), String> {
        self.files = files.iter().map(|f| (absolute(f), f.clone())).collect();
        let want: BTreeSet<PathBuf> = self
            .files
            .keys()
            .filter_map(|f| f.parent().map(Path::to_path_buf))
            .collect();
        for gone in self.dirs.difference(&want).cloned().collect::<Vec<_>>() {
            let _ = self.debouncer.unwatch(&gone);
            self.dirs.remove(&gone);
        }
        let mut errors = Vec::new();
        for dir in want {
            if self.dirs.contains(&dir) {
                continue;
            }
            match self.debouncer.watch(&dir, RecursiveMode::NonRecursive) {
                Ok(()) => {
                    self.dirs.insert(dir);
                }
                Err(e) => errors.push(format!("cannot watch {}: {e}", dir.display())),
            }
        }
        if errors.is_empty() {
            Ok(())
        } else {
            Err(errors.join("; "))
        }
    }

    /// Whether any of the reported paths is one of the pair's files.
    pub fn concerns(&self, paths: &[PathBuf]) -> bool {
        paths.iter().any(|p| self.files.contains_key(p))
    }

    /// The watched files, as the pair names them.
    pub fn files(&self) -> impl Iterator<Item = &PathBuf> {
        self.files.values()
    }
}
