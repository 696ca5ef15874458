//! The recovery file: the unwritten design and new candidates of an explorer stopped by a
//! signal (SIGTERM, SIGINT, SIGHUP) or a panic, offered back by the next `gsd PAIR`.
//!
//! It lives in the user's state folder, not beside the pair (the pair's folder may be
//! read-only, shared, or gone): `$XDG_STATE_HOME/gsd/recovery/` (`~/.local/state/gsd/
//! recovery/` when `XDG_STATE_HOME` is unset or not absolute), one file per pair, named
//! after the pair's folder and a hash of the pair's absolute path, e.g.
//! `greenhouse-3f2a…e1.toml`; the bundled sample's is `embedded-greenhouse.toml`. The file
//! records that path too, so a file is never offered for another pair. Answering the offer
//! with `n`, a successful `w`, or quitting with `q` deletes it.

use super::model::Extra;
use super::source::PairSource;
use super::watch::absolute;
use crate::pair::Target;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// The unwritten work, as saved.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Recovered {
    /// Which pair it belongs to: its absolute manifest (or robot problem) path.
    pub pair: String,
    /// When it was saved, in seconds since 1970 (UTC).
    pub saved_at: u64,
    /// The design, by modification name.
    pub design: Vec<String>,
    /// The candidates added in the explorer.
    pub candidates: Vec<Extra>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    pair: String,
    saved_at: u64,
    #[serde(default)]
    design: Vec<String>,
    #[serde(default)]
    candidates: Vec<Candidate>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Candidate {
    name: String,
    atom: String,
    add: bool,
    target: String,
}

fn target_name(t: Target) -> &'static str {
    match t {
        Target::Both => "both",
        Target::Robot => "robot",
        Target::Human => "human",
    }
}

/// The pair's identity in a recovery file: the absolute path it is loaded from.
pub fn pair_key(source: &PairSource) -> String {
    match source {
        PairSource::Embedded => "<embedded>/greenhouse".into(),
        PairSource::Manifest(p) if p.is_dir() => {
            absolute(&p.join("pair.toml")).display().to_string()
        }
        PairSource::Manifest(p) => absolute(p).display().to_string(),
        PairSource::Files(f, _) => absolute(&f.robot_problem).display().to_string(),
    }
}

/// The folder recovery files live in (see the module docs), if a home can be found.
pub fn state_dir() -> Option<PathBuf> {
    let xdg = std::env::var_os("XDG_STATE_HOME")
        .map(PathBuf::from)
        .filter(|p| p.is_absolute());
    let base = match xdg {
        Some(p) => p,
        None => PathBuf::from(std::env::var_os("HOME")?)
            .join(".local")
            .join("state"),
    };
    Some(base.join("gsd").join("recovery"))
}

/// Where the recovery file of this pair lives, if anywhere.
pub fn path_for(source: &PairSource) -> Option<PathBuf> {
    let dir = state_dir()?;
    if source.is_embedded() {
        return Some(dir.join("embedded-greenhouse.toml"));
    }
    let key = pair_key(source);
    let folder = Path::new(&key)
        .parent()
        .and_then(Path::file_name)
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let folder: String = folder
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .take(40)
        .collect();
    Some(dir.join(format!("{folder}-{:016x}.toml", fnv1a(key.as_bytes()))))
}

/// FNV-1a, 64 bits: a hash that stays the same across builds and Rust versions.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

pub fn now() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// Write `r` to `path` (its folder created): a temporary file renamed over, so a stop in
/// the middle never leaves half a file.
pub fn save(path: &Path, r: &Recovered) -> std::io::Result<()> {
    let file = File {
        pair: r.pair.clone(),
        saved_at: r.saved_at,
        design: r.design.clone(),
        candidates: r
            .candidates
            .iter()
            .map(|e| Candidate {
                name: e.name.clone(),
                atom: e.atom.clone(),
                add: e.add,
                target: target_name(e.target).into(),
            })
            .collect(),
    };
    let body = toml::to_string(&file).map_err(std::io::Error::other)?;
    let text = format!(
        "# The unwritten work of a gsd explorer that was stopped (saved at {}).\n\
         # The next `gsd` on the pair offers to restore it.\n{body}",
        utc_label(r.saved_at)
    );
    // The state folder is the explorer's own: making it asks the user nothing.
    std::fs::create_dir_all(path.parent().unwrap_or(Path::new(".")))?;
    super::manifest::write_atomic(path, &text)
}

/// Read the recovery file at `path`: `Ok(None)` when there is none.
pub fn load(path: &Path) -> Result<Option<Recovered>, String> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("cannot read {}: {e}", path.display())),
    };
    let file: File =
        toml::from_str(&text).map_err(|e| format!("{}: {}", path.display(), e.message()))?;
    let mut candidates = Vec::new();
    for c in file.candidates {
        let target = Target::parse(&c.target)
            .ok_or_else(|| format!("{}: unknown target `{}`", path.display(), c.target))?;
        candidates.push(Extra {
            name: c.name,
            atom: c.atom,
            add: c.add,
            target,
        });
    }
    Ok(Some(Recovered {
        pair: file.pair,
        saved_at: file.saved_at,
        design: file.design,
        candidates,
    }))
}

/// Delete the recovery file; one that is not there is fine.
pub fn discard(path: &Path) -> std::io::Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

/// `2026-12-16 13:40 UTC` for seconds since 1970.
pub fn utc_label(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let (y, m, d) = civil_from_days(days);
    let rem = secs % 86_400;
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60
    )
}

/// The proleptic Gregorian date of a day count since 1970-01-01 (Howard Hinnant's
/// `civil_from_days`).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_by_hand() {
        assert_eq!(utc_label(0), "1970-01-01 00:00 UTC");
        // 2000-03-01 is day 11017 (30 years of 365 days + 7 leap days + Jan 31 + Feb 29).
        assert_eq!(utc_label(11_017 * 86_400 + 3_660), "2000-03-01 01:01 UTC");
        // 2024-02-29 is day 19782.
        assert_eq!(utc_label(19_782 * 86_400), "2024-02-29 00:00 UTC");
    }

    #[test]
    fn fnv_reference_values() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
