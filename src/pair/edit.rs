//! Writing a manifest by editing the document (`toml_edit`, as cargo does for `Cargo.toml`):
//! over an existing `pair.toml` only what differs changes, so the user's comments, key order
//! and formatting stay; the list of [`Change`]s says what a write would do, for the prompt
//! that asks before it.

use super::Limit;
use super::candidates::Target;
use super::manifest::{ManifestOut, ModificationOut};
use toml_edit::{Array, ArrayOfTables, DocumentMut, Item, Table, TableLike, Value};

/// The first line of the comment the explorer writes at the top of a manifest.
pub const HEADER_MARK: &str = "# Written by the gsd explorer.";

/// The comment at the top of a written manifest: the design when written.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Header {
    /// Comment lines after [`HEADER_MARK`], each starting with `# `.
    pub lines: Vec<String>,
    /// The design, for the prompt: `none`, or `fix-a, fix-b (cost 2)`.
    pub design: String,
}

/// One thing a write changes in an existing manifest.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Change {
    /// The file does not exist yet.
    Created,
    /// A key is set to a new value (`name`, `robot.domain`, `search.max_upper`, …).
    Set(&'static str),
    /// A key is removed.
    Removed(&'static str),
    AddedModification(String),
    UpdatedModification(String),
    RemovedModification(String),
    /// The design recorded in the header comment differs from the one there.
    RecordedDesign(String),
}

/// The text to write and what it changes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Edited {
    pub text: String,
    pub changes: Vec<Change>,
}

/// How paths are compared: whether the manifest's `old` text names the same file as `new`.
pub type SamePath<'a> = &'a dyn Fn(&str, &str) -> bool;

/// The manifest text for `out`: `existing` edited in place when there is one, a fresh
/// document otherwise. `default_name` is the name the loader gives a manifest without a
/// `name` key (its folder's), so that an absent name is not added for nothing.
pub fn write(
    existing: Option<&str>,
    out: &ManifestOut,
    header: &Header,
    default_name: &str,
    same_path: SamePath,
) -> Result<Edited, String> {
    let (old_header, body) = match existing {
        Some(text) => split_header(text),
        None => (None, ""),
    };
    let mut doc: DocumentMut = body
        .parse()
        .map_err(|e: toml_edit::TomlError| format!("the existing file is not valid TOML: {e}"))?;
    let mut changes = Vec::new();
    let fresh = existing.is_none();
    if fresh {
        changes.push(Change::Created);
    }
    let mut ed = Editor {
        changes: &mut changes,
    };
    let root = doc.as_table_mut();
    if fresh || root.contains_key("name") || out.name != default_name {
        ed.set(root, "name", "name", &out.name, |a, b| a == b);
    }
    ed.set_opt_str(
        root,
        "description",
        "description",
        out.description.as_deref(),
    );
    let robot = sub_table(root, "robot")?;
    ed.set(
        robot,
        "domain",
        "robot.domain",
        &out.robot_domain,
        same_path,
    );
    ed.set(
        robot,
        "problem",
        "robot.problem",
        &out.robot_problem,
        same_path,
    );
    let human = sub_table(root, "human")?;
    match &out.human_domain {
        Some(d) => ed.set(human, "domain", "human.domain", d, same_path),
        None => {
            let same_as_robot = human
                .get("domain")
                .and_then(Item::as_str)
                .is_none_or(|d| same_path(d, &out.robot_domain));
            if !same_as_robot {
                human.remove("domain");
                ed.changes.push(Change::Removed("human.domain"));
            }
        }
    }
    ed.set(
        human,
        "problem",
        "human.problem",
        &out.human_problem,
        same_path,
    );
    ed.modifications(&mut doc, &out.modifications)?;
    ed.search(&mut doc, out.max_lower, out.max_upper)?;

    let new_header = header_text(header);
    if old_header != Some(new_header.as_str()) {
        changes.push(Change::RecordedDesign(header.design.clone()));
    }
    // One blank line after the header, which `split_header` takes off again.
    Ok(Edited {
        text: format!("{new_header}\n{doc}"),
        changes,
    })
}

/// What a write changes, in words, e.g. "adds 2 modifications (fix-a, fix-b) and records the
/// design fix-a (cost 1)".
pub fn describe(changes: &[Change]) -> String {
    if changes.contains(&Change::Created) {
        return "creates it".into();
    }
    let mut parts = Vec::new();
    let mods = |f: fn(&Change) -> Option<&String>| -> Vec<&String> {
        changes.iter().filter_map(f).collect()
    };
    for (verb, names) in [
        (
            "adds",
            mods(|c| match c {
                Change::AddedModification(n) => Some(n),
                _ => None,
            }),
        ),
        (
            "updates",
            mods(|c| match c {
                Change::UpdatedModification(n) => Some(n),
                _ => None,
            }),
        ),
        (
            "removes",
            mods(|c| match c {
                Change::RemovedModification(n) => Some(n),
                _ => None,
            }),
        ),
    ] {
        if !names.is_empty() {
            let list: Vec<&str> = names.iter().map(|n| n.as_str()).collect();
            let plural = if names.len() == 1 { "" } else { "s" };
            parts.push(format!(
                "{verb} {} modification{plural} ({})",
                names.len(),
                list.join(", ")
            ));
        }
    }
    let keys: Vec<&str> = changes
        .iter()
        .filter_map(|c| match c {
            Change::Set(k) => Some(*k),
            _ => None,
        })
        .collect();
    if !keys.is_empty() {
        parts.push(format!("sets {}", keys.join(", ")));
    }
    let removed: Vec<&str> = changes
        .iter()
        .filter_map(|c| match c {
            Change::Removed(k) => Some(*k),
            _ => None,
        })
        .collect();
    if !removed.is_empty() {
        parts.push(format!("removes {}", removed.join(", ")));
    }
    for c in changes {
        if let Change::RecordedDesign(d) = c {
            parts.push(format!("records the design {d} in its header comment"));
        }
    }
    match parts.len() {
        0 => "changes nothing".into(),
        1 => parts.remove(0),
        _ => {
            let last = parts.pop().unwrap_or_default();
            format!("{} and {last}", parts.join(", "))
        }
    }
}

/// The explorer's own header comment at the top of `text`, if there is one, and the rest
/// (without the blank line that follows the header).
fn split_header(text: &str) -> (Option<&str>, &str) {
    if !text.starts_with(HEADER_MARK) {
        return (None, text);
    }
    let mut end = 0;
    for line in text.split_inclusive('\n') {
        let ours = (end == 0 && line.trim_end() == HEADER_MARK)
            || line.starts_with("# Design when written:")
            || line.starts_with("# Check it:");
        if !ours {
            break;
        }
        end += line.len();
    }
    let (head, rest) = text.split_at(end);
    (Some(head), rest.strip_prefix('\n').unwrap_or(rest))
}

fn header_text(h: &Header) -> String {
    let mut s = format!("{HEADER_MARK}\n");
    for l in &h.lines {
        s.push_str(l);
        s.push('\n');
    }
    s
}

/// The table under `key`, made (or remade, if it is not a table) when missing.
fn sub_table<'t>(root: &'t mut Table, key: &str) -> Result<&'t mut dyn TableLike, String> {
    let is_table = root.get(key).is_some_and(|i| i.is_table_like());
    if !is_table {
        root.insert(key, Item::Table(Table::new()));
    }
    root.get_mut(key)
        .and_then(Item::as_table_like_mut)
        .ok_or_else(|| format!("cannot edit the [{key}] table"))
}

/// Replace the value under `key`, keeping its comments and spacing.
fn replace(table: &mut dyn TableLike, key: &str, mut new: Value) {
    if let Some(Item::Value(old)) = table.get(key) {
        *new.decor_mut() = old.decor().clone();
    }
    table.insert(key, Item::Value(new));
}

fn integer(n: u64, what: &str) -> Result<Value, String> {
    i64::try_from(n)
        .map(Value::from)
        .map_err(|_| format!("{what} {n} is above 2^63 - 1, the largest integer TOML can write"))
}

fn string_array(v: &[String]) -> Value {
    Value::Array(v.iter().map(String::as_str).collect::<Array>())
}

/// Strings of an array, or `None` when the item is something else.
fn strings(item: Option<&Item>) -> Option<Vec<String>> {
    match item {
        None => Some(Vec::new()),
        Some(i) => i
            .as_array()?
            .iter()
            .map(|v| v.as_str().map(str::to_string))
            .collect(),
    }
}

/// Atoms and action names compare by their words, as the loader reads them.
fn same_words(a: &[String], b: &[String]) -> bool {
    let norm = |s: &String| {
        s.to_lowercase()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    };
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| norm(x) == norm(y))
}

/// Edits that record what they change.
struct Editor<'a> {
    changes: &'a mut Vec<Change>,
}

impl Editor<'_> {
    /// Set a string key unless it already says the same (by `same`).
    fn set(
        &mut self,
        table: &mut dyn TableLike,
        key: &str,
        path: &'static str,
        want: &str,
        same: impl Fn(&str, &str) -> bool,
    ) {
        let keep = table
            .get(key)
            .and_then(Item::as_str)
            .is_some_and(|old| same(old, want));
        if !keep {
            replace(table, key, Value::from(want));
            self.changes.push(Change::Set(path));
        }
    }

    fn set_opt_str(
        &mut self,
        table: &mut dyn TableLike,
        key: &str,
        path: &'static str,
        want: Option<&str>,
    ) {
        match want {
            Some(w) => self.set(table, key, path, w, |a, b| a == b),
            None => {
                if table.remove(key).is_some() {
                    self.changes.push(Change::Removed(path));
                }
            }
        }
    }

    /// `[[modification]]`: existing tables are matched by name and edited key by key; new
    /// ones are appended after them; tables of modifications the pair no longer has go.
    fn modifications(
        &mut self,
        doc: &mut DocumentMut,
        want: &[ModificationOut],
    ) -> Result<(), String> {
        let root = doc.as_table_mut();
        let is_array = root
            .get("modification")
            .is_some_and(|i| i.is_array_of_tables());
        if !is_array {
            if want.is_empty() {
                if root.remove("modification").is_some() {
                    self.changes.push(Change::Removed("modification"));
                }
                return Ok(());
            }
            // New tables go before `[search]`: after the last table that is not it.
            let position = root
                .iter()
                .filter(|(k, _)| *k != "search")
                .filter_map(|(_, i)| i.as_table().and_then(Table::position))
                .max();
            root.insert("modification", Item::ArrayOfTables(ArrayOfTables::new()));
            let Some(aot) = root
                .get_mut("modification")
                .and_then(Item::as_array_of_tables_mut)
            else {
                return Err("cannot add the [[modification]] tables".into());
            };
            for m in want {
                let mut t = new_modification(m)?;
                t.set_position(position);
                aot.push(t);
                self.changes.push(Change::AddedModification(m.name.clone()));
            }
            return Ok(());
        }
        let Some(aot) = root
            .get_mut("modification")
            .and_then(Item::as_array_of_tables_mut)
        else {
            return Err("cannot edit the [[modification]] tables".into());
        };
        let name_of = |t: &Table| t.get("name").and_then(Item::as_str).map(str::to_string);
        let mut removed = Vec::new();
        aot.retain(|t| {
            let keep = name_of(t).is_some_and(|n| want.iter().any(|m| m.name == n));
            if !keep {
                removed.push(name_of(t).unwrap_or_else(|| "(unnamed)".into()));
            }
            keep
        });
        self.changes
            .extend(removed.into_iter().map(Change::RemovedModification));
        for m in want {
            let existing = aot
                .iter_mut()
                .find(|t| name_of(t).as_deref() == Some(m.name.as_str()));
            match existing {
                Some(t) => {
                    if update_modification(t, m)? {
                        self.changes
                            .push(Change::UpdatedModification(m.name.clone()));
                    }
                }
                None => {
                    aot.push(new_modification(m)?);
                    self.changes.push(Change::AddedModification(m.name.clone()));
                }
            }
        }
        Ok(())
    }

    fn search(
        &mut self,
        doc: &mut DocumentMut,
        lower: Option<Limit>,
        upper: Option<Limit>,
    ) -> Result<(), String> {
        let root = doc.as_table_mut();
        if lower.is_none() && upper.is_none() && !root.contains_key("search") {
            return Ok(());
        }
        let search = sub_table(root, "search")?;
        for (key, path, want) in [
            ("max_lower", "search.max_lower", lower),
            ("max_upper", "search.max_upper", upper),
        ] {
            let old = search.get(key).and_then(|i| match i.as_str() {
                Some("any") => Some(Some(Limit::Any)),
                Some(_) => Some(None),
                None => i
                    .as_integer()
                    .map(|n| usize::try_from(n).ok().map(Limit::AtMost)),
            });
            match want {
                None => {
                    if search.remove(key).is_some() {
                        self.changes.push(Change::Removed(path));
                    }
                }
                Some(w) if old == Some(Some(w)) => {}
                Some(Limit::Any) => {
                    replace(search, key, Value::from("any"));
                    self.changes.push(Change::Set(path));
                }
                Some(Limit::AtMost(k)) => {
                    replace(search, key, integer(k as u64, key)?);
                    self.changes.push(Change::Set(path));
                }
            }
        }
        if search.is_empty() {
            root.remove("search");
        }
        Ok(())
    }
}

/// A `[[modification]]` table with every key, in the order the manifest documents them.
fn new_modification(m: &ModificationOut) -> Result<Table, String> {
    let mut t = Table::new();
    t.insert("name", toml_edit::value(m.name.as_str()));
    if let Some(d) = &m.description {
        t.insert("description", toml_edit::value(d.as_str()));
    }
    t.insert("cost", Item::Value(integer(m.cost, "cost")?));
    t.insert("add", Item::Value(string_array(&m.add)));
    t.insert("remove", Item::Value(string_array(&m.remove)));
    t.insert("target", toml_edit::value(m.target.name()));
    if !m.disable.is_empty() {
        t.insert("disable", Item::Value(string_array(&m.disable)));
    }
    Ok(t)
}

/// Edit an existing `[[modification]]` table to say `m`, key by key; whether anything changed.
fn update_modification(t: &mut Table, m: &ModificationOut) -> Result<bool, String> {
    let mut changed = false;
    if t.get("description").and_then(Item::as_str) != m.description.as_deref() {
        match &m.description {
            Some(d) => replace(t, "description", Value::from(d.as_str())),
            None => {
                t.remove("description");
            }
        }
        changed = true;
    }
    let cost = t.get("cost").map_or(Some(1), |i| {
        i.as_integer().and_then(|n| u64::try_from(n).ok())
    });
    if cost != Some(m.cost) {
        replace(t, "cost", integer(m.cost, "cost")?);
        changed = true;
    }
    for (key, want) in [
        ("add", &m.add),
        ("remove", &m.remove),
        ("disable", &m.disable),
    ] {
        let same = strings(t.get(key)).is_some_and(|old| same_words(&old, want));
        if !same {
            replace(t, key, string_array(want));
            changed = true;
        }
    }
    let target = t
        .get("target")
        .map_or(Some(Target::Both), |i| i.as_str().and_then(Target::parse));
    if target != Some(m.target) {
        replace(t, "target", Value::from(m.target.name()));
        changed = true;
    }
    Ok(changed)
}
