//! Noticing the pair's files disappear: a folder renamed or deleted away while the explorer
//! is open sends the watcher nothing about the files themselves (the watch follows the
//! folder's inode, or dies with it), so the explorer looks for the files itself, once a
//! second, and says so in the status line until they are back. The loaded pair stays.

use super::app::App;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// How often the files are looked for.
pub const EVERY: Duration = Duration::from_secs(1);

impl App {
    /// The files whose absence is reported: the manifest, or the four files without one.
    fn presence_files(&self) -> Vec<PathBuf> {
        match &self.pair.files.manifest {
            Some(m) => vec![m.clone()],
            None => self.pair.files.all(),
        }
    }

    /// Look for the pair's files if [`EVERY`] has passed since the last look.
    pub(crate) fn check_presence_now_and_then(&mut self) {
        if self.source.is_embedded() {
            return;
        }
        let now = Instant::now();
        if self.presence_checked.is_some_and(|t| now - t < EVERY) {
            return;
        }
        self.presence_checked = Some(now);
        self.check_presence();
    }

    /// Look for the pair's files now; on a change, say so (and reload once they are back).
    pub(crate) fn check_presence(&mut self) {
        let gone: Vec<PathBuf> = self
            .presence_files()
            .into_iter()
            .filter(|f| !f.exists())
            .collect();
        let was_missing = self.missing.is_some();
        if gone.is_empty() {
            self.missing = None;
            if was_missing {
                self.say("the pair's files are back");
                self.start_reload(false);
            }
            return;
        }
        let names: Vec<String> = gone
            .iter()
            .map(|f| {
                f.file_name()
                    .map_or_else(|| f.display().to_string(), |n| n.to_string_lossy().into())
            })
            .collect();
        self.missing = Some(format!(
            "{} {} moved or deleted: w writes it back; the last loaded pair stays loaded",
            names.join(", "),
            if names.len() == 1 { "was" } else { "were" }
        ));
    }

    /// While the pair's files are gone: what the status line says about it.
    pub fn missing_files(&self) -> Option<&str> {
        self.missing.as_deref()
    }
}
