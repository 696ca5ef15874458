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

/// The event for a batch of debounced file-system events; `None` when nothing matters.
fn event_of(r: DebounceEventResult) -> Option<Event> {
    match r {
        Ok(evs) => {
            let paths: Vec<PathBuf> = evs
                .iter()
                .filter(|e| !e.kind.is_access())
                .flat_map(|e| e.paths.iter().cloned())
                .collect();
            (!paths.is_empty()).then_some(Event::Files(paths))
        }
        Err(errs) => Some(Event::WatchError(
            errs.iter()
                .map(|e| e.to_string())
                .collect::<Vec<_>>()
                .join("; "),
        )),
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
            // A panic here would end notify's thread silently and the watching with it.
            let to_event = std::panic::AssertUnwindSafe(|| event_of(r));
            let ev = match std::panic::catch_unwind(to_event) {
                Ok(Some(ev)) => ev,
                Ok(None) => return,
                Err(p) => Event::ThreadPanicked {
                    thread: "file watcher",
                    report: super::threads::panic_report(p.as_ref()),
                },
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
