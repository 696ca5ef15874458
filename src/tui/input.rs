//! Keys and mouse: what each input does to the state. Popups take the keys while open; on
//! the main screen the key map of `keys` decides.

use super::app::{App, AtomRow, Bound, CANDIDATE_KINDS, Overlay, Pane, SearchState};
use super::keys::{self, Action};
use super::manifest;
use super::ui::layout::{self, Areas};
use crate::design::Outcome;
use crate::pair::Design;
use crossterm::event::{
    KeyCode, KeyEvent, KeyEventKind, KeyModifiers, MouseButton, MouseEvent, MouseEventKind,
};
use ratatui::layout::{Position, Rect};
use std::path::PathBuf;

const PAGE: usize = 8;

impl App {
    pub(crate) fn on_key(&mut self, key: KeyEvent) {
        if key.kind == KeyEventKind::Release {
            return;
        }
        if self.overlay.is_some() {
            self.overlay_key(key);
            return;
        }
        let Some(action) = keys::action_for(key) else {
            return;
        };
        self.notice = None;
        if action != Action::Quit {
            self.quit_asked = false;
        }
        self.act(action);
    }

    fn act(&mut self, action: Action) {
        match action {
            Action::Up => self.move_sel(-1),
            Action::Down => self.move_sel(1),
            Action::PageUp => self.move_sel(-(PAGE as isize)),
            Action::PageDown => self.move_sel(PAGE as isize),
            Action::NextPane => self.cycle_pane(1),
            Action::PrevPane => self.cycle_pane(-1),
            Action::Toggle | Action::Apply => match self.focus {
                Pane::Mods => self.toggle(self.sel_mod),
                Pane::Suggestions => self.apply_found(self.sel_found),
                Pane::Atoms => self.atom_action(None),
                Pane::Witness => {}
            },
            Action::ToggleNth(n) => {
                if n < self.pair.modifications.len() {
                    self.toggle(n);
                } else {
                    self.say(format!(
                        "there is no modification {} (the pair has {})",
                        n + 1,
                        self.pair.modifications.len()
                    ));
                }
            }
            Action::ClearDesign => self.set_design(Design::empty(), true),
            Action::Search => {
                if matches!(self.search, SearchState::Running { .. }) {
                    self.say("already searching (Esc cancels)");
                } else {
                    self.start_search();
                }
            }
            Action::Frontier => self.open_frontier(),
            Action::Cancel => {
                if self.cancel_search() {
                    self.say("cancelling the search…");
                } else if !matches!(self.search, SearchState::Idle) {
                    self.search = SearchState::Idle;
                    if self.focus == Pane::Suggestions {
                        self.focus = Pane::Mods;
                    }
                }
            }
            Action::Undo => self.undo(),
            Action::Redo => self.redo(),
            Action::Write => {
                self.overlay = Some(Overlay::Write {
                    path: self
                        .last_write
                        .clone()
                        .unwrap_or_else(|| manifest::default_path(&self.source))
                        .display()
                        .to_string(),
                    confirm: Vec::new(),
                    changes: None,
                    error: None,
                })
            }
            Action::Theme => self.next_theme(),
            Action::NextPlans => self.next_plans(),
            Action::Explain => self.overlay = Some(Overlay::Explain { scroll: 0 }),
            Action::Help => self.overlay = Some(Overlay::Help { scroll: 0 }),
            Action::Quit => match self.unsaved() {
                Some(work) if !self.quit_asked => {
                    self.quit_asked = true;
                    self.say(format!(
                        "q again quits without writing · w writes · not written: {work}"
                    ));
                }
                _ => {
                    // The user chose to quit: nothing of this pair is left to recover.
                    self.discard_recovery();
                    self.quit = true;
                }
            },
            Action::SwitchBound => {
                self.witness_scroll = 0;
                self.bound = match self.bound {
                    Bound::Lower => Bound::Upper,
                    Bound::Upper => Bound::Lower,
                }
            }
            Action::AddAtom => self.atom_action(Some(0)),
            Action::RemoveAtom => self.atom_action(Some(3)),
            Action::FindAtom => {
                self.overlay = Some(Overlay::Find {
                    query: String::new(),
                    sel: 0,
                })
            }
            Action::FoldShared => {
                self.show_shared = !self.show_shared;
                self.sel_atom = self.sel_atom.min(self.atom_rows().len().saturating_sub(1));
            }
            Action::Reload => self.start_reload(true),
        }
    }

    /// On the selected atom: open the new-candidate popup (`preset` picks its first choice).
    fn atom_action(&mut self, preset: Option<usize>) {
        if self.focus != Pane::Atoms {
            self.say("select an atom in the initial-states pane (Tab), or find any atom with /");
            return;
        }
        match self.atom_rows().get(self.sel_atom).copied() {
            Some(AtomRow::Folded(_)) => {
                self.show_shared = true;
            }
            Some(row) => {
                if let Some(atom) = row.atom() {
                    self.overlay = Some(Overlay::NewCandidate {
                        atom,
                        sel: preset.unwrap_or(0),
                    });
                }
            }
            None => {}
        }
    }

    fn panes(&self) -> Vec<Pane> {
        let mut v = vec![Pane::Mods];
        if !matches!(self.search, SearchState::Idle) {
            v.push(Pane::Suggestions);
        }
        v.push(Pane::Atoms);
        v.push(Pane::Witness);
        v
    }

    fn cycle_pane(&mut self, step: isize) {
        let panes = self.panes();
        let i = panes.iter().position(|p| *p == self.focus).unwrap_or(0) as isize;
        let n = panes.len() as isize;
        self.focus = panes[((i + step).rem_euclid(n)) as usize];
    }

    fn found_len(&self) -> usize {
        match &self.search {
            SearchState::Done { result, .. } => match &result.outcome {
                Outcome::Found { designs, .. } => designs.len(),
                Outcome::None(_) => 0,
            },
            _ => 0,
        }
    }

    fn move_sel(&mut self, step: isize) {
        let (sel, len) = match self.focus {
            Pane::Mods => (&mut self.sel_mod, self.pair.modifications.len()),
            Pane::Suggestions => {
                let n = self.found_len();
                (&mut self.sel_found, n)
            }
            Pane::Atoms => {
                let n = self.atom_rows().len();
                (&mut self.sel_atom, n)
            }
            Pane::Witness => {
                let areas = Areas::compute(Rect::new(0, 0, self.size.0, self.size.1), self);
                let area = match (areas.witness_upper, self.bound) {
                    (Some(upper), Bound::Upper) => upper,
                    _ => areas.witness,
                };
                let n = super::ui::max_scroll(self, area) + 1;
                (&mut self.witness_scroll, n)
            }
        };
        if len == 0 {
            *sel = 0;
            return;
        }
        let v = (*sel as isize + step).clamp(0, len as isize - 1);
        *sel = v as usize;
    }

    // ----- popups -----

    fn overlay_key(&mut self, key: KeyEvent) {
        let Some(mut ov) = self.overlay.take() else {
            return;
        };
        let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
        if ctrl && key.code == KeyCode::Char('c') {
            if matches!(ov, Overlay::Restore(_)) {
                // Quitting before answering the offer keeps the recovery file for next time.
                self.quit = true;
                return;
            }
            // Like `q` on the main screen, with its guard for unwritten work.
            self.act(Action::Quit);
            return;
        }
        let keep = match &mut ov {
            Overlay::Frontier { sel } => self.frontier_key(key.code, sel),
            Overlay::Restore(r) => match key.code {
                KeyCode::Char('y') | KeyCode::Char('Y') => {
                    let r = r.clone();
                    self.restore(&r);
                    false
                }
                KeyCode::Char('n') | KeyCode::Char('N') | KeyCode::Esc => {
                    self.discard_recovery();
                    if self.notice.is_none() {
                        self.say("discarded the unwritten work of the last session");
                    }
                    false
                }
                _ => true,
            },
            Overlay::Help { scroll } | Overlay::Explain { scroll } => match key.code {
                KeyCode::Up | KeyCode::Char('k') => {
                    *scroll = scroll.saturating_sub(1);
                    true
                }
                KeyCode::Down | KeyCode::Char('j') => {
                    *scroll = scroll.saturating_add(1);
                    true
                }
                KeyCode::PageUp => {
                    *scroll = scroll.saturating_sub(PAGE as u16);
                    true
                }
                KeyCode::PageDown | KeyCode::Char(' ') => {
                    *scroll = scroll.saturating_add(PAGE as u16);
                    true
                }
                _ => false,
            },
            Overlay::Find { query, sel } => match key.code {
                KeyCode::Esc => false,
                KeyCode::Up => {
                    *sel = sel.saturating_sub(1);
                    true
                }
                KeyCode::Down => {
                    *sel += 1;
                    true
                }
                KeyCode::Backspace => {
                    query.pop();
                    *sel = 0;
                    true
                }
                KeyCode::Enter => {
                    let found = self.find_atoms(query);
                    match found.get((*sel).min(found.len().saturating_sub(1))) {
                        Some(&atom) => {
                            ov = Overlay::NewCandidate { atom, sel: 0 };
                            true
                        }
                        None => true,
                    }
                }
                KeyCode::Char(c) if !ctrl => {
                    query.push(c);
                    *sel = 0;
                    true
                }
                _ => true,
            },
            Overlay::NewCandidate { atom, sel } => {
                let atom = *atom;
                match key.code {
                    KeyCode::Esc => false,
                    KeyCode::Up | KeyCode::Char('k') => {
                        *sel = sel.saturating_sub(1);
                        true
                    }
                    KeyCode::Down | KeyCode::Char('j') => {
                        *sel = (*sel + 1).min(CANDIDATE_KINDS.len() - 1);
                        true
                    }
                    KeyCode::Enter | KeyCode::Char(' ') => {
                        let (add, target) = CANDIDATE_KINDS[(*sel).min(5)];
                        self.add_candidate(atom, add, target);
                        false
                    }
                    KeyCode::Char(c @ '1'..='6') => {
                        let i = c as usize - '1' as usize;
                        let (add, target) = CANDIDATE_KINDS[i];
                        self.add_candidate(atom, add, target);
                        false
                    }
                    _ => true,
                }
            }
            Overlay::Write {
                path,
                confirm,
                error,
                ..
            } => {
                if !confirm.is_empty() {
                    match key.code {
                        KeyCode::Char('y') | KeyCode::Char('Y') => {
                            let p = path.clone();
                            return self.write_manifest(&p, true);
                        }
                        KeyCode::Char('n') | KeyCode::Char('N') | KeyCode::Esc => {
                            confirm.clear();
                            true
                        }
                        _ => true,
                    }
                } else {
                    match key.code {
                        KeyCode::Esc => false,
                        KeyCode::Enter => {
                            let p = path.clone();
                            return self.write_manifest(&p, false);
                        }
                        KeyCode::Backspace => {
                            path.pop();
                            *error = None;
                            true
                        }
                        KeyCode::Char(c) if !ctrl => {
                            path.push(c);
                            *error = None;
                            true
                        }
                        _ => true,
                    }
                }
            }
        };
        if keep {
            self.overlay = Some(ov);
        }
    }

    /// Write the manifest (and, for the embedded sample, its PDDL files) to `path`; without
    /// `force`, existing files are listed for confirmation first.
    fn write_manifest(&mut self, path: &str, force: bool) {
        let out = PathBuf::from(path.trim());
        let planned = match manifest::files_for(self, &out) {
            Ok(p) => p,
            Err(e) => {
                self.overlay = Some(Overlay::Write {
                    path: path.to_string(),
                    confirm: Vec::new(),
                    changes: None,
                    error: Some(e),
                });
                return;
            }
        };
        let files = planned.files;
        let existing: Vec<PathBuf> = files
            .iter()
            .filter(|(p, _)| p.exists())
            .map(|(p, _)| p.clone())
            .collect();
        if !force && !existing.is_empty() {
            self.overlay = Some(Overlay::Write {
                path: path.to_string(),
                confirm: existing,
                changes: planned.changes,
                error: None,
            });
            return;
        }
        for (p, text) in &files {
            if let Err(e) = manifest::write_atomic(p, text) {
                self.overlay = Some(Overlay::Write {
                    path: path.to_string(),
                    confirm: Vec::new(),
                    changes: None,
                    error: Some(format!("cannot write {}: {e}", p.display())),
                });
                return;
            }
        }
        self.last_write = Some(out.clone());
        self.saved = (self.extras.clone(), self.design.clone());
        self.discard_recovery();
        let mut msg = format!("wrote {}", out.display());
        if !self.design.is_empty() {
            let args: Vec<String> = self
                .design_names()
                .iter()
                .map(|n| format!("--apply '{n}'"))
                .collect();
            msg.push_str(&format!(
                " · check: gsd bounds {} {}",
                out.display(),
                args.join(" ")
            ));
        }
        self.say(msg);
    }

    // ----- mouse -----

    pub(crate) fn on_mouse(&mut self, m: MouseEvent) {
        let area = Rect::new(0, 0, self.size.0, self.size.1);
        let areas = Areas::compute(area, self);
        if areas.too_small {
            return;
        }
        let at = Position::new(m.column, m.row);
        match m.kind {
            MouseEventKind::Down(MouseButton::Left) => {
                if self.overlay.is_some() {
                    if matches!(
                        self.overlay,
                        Some(Overlay::Help { .. } | Overlay::Explain { .. })
                    ) {
                        self.overlay = None;
                    }
                    return;
                }
                self.click(&areas, at);
            }
            MouseEventKind::ScrollUp | MouseEventKind::ScrollDown => {
                let step = if m.kind == MouseEventKind::ScrollUp {
                    -1
                } else {
                    1
                };
                if let Some(Overlay::Help { scroll } | Overlay::Explain { scroll }) =
                    &mut self.overlay
                {
                    *scroll = (*scroll as isize + step).max(0) as u16;
                    return;
                }
                if let Some(p) = areas.pane_at(at) {
                    self.focus = p;
                    self.move_sel(step);
                }
            }
            _ => {}
        }
    }

    fn click(&mut self, areas: &Areas, at: Position) {
        self.notice = None;
        if let Some(i) = layout::row_at(
            areas.mods_list,
            at,
            self.sel_mod,
            self.pair.modifications.len(),
        ) {
            self.focus = Pane::Mods;
            self.toggle(i);
        } else if let Some(i) = areas
            .found_list
            .and_then(|r| layout::row_at(r, at, self.sel_found, self.found_len()))
        {
            self.focus = Pane::Suggestions;
            self.apply_found(i);
        } else if let Some(i) =
            layout::row_at(areas.atoms_list, at, self.sel_atom, self.atom_rows().len())
        {
            self.focus = Pane::Atoms;
            self.sel_atom = i;
            if let Some(AtomRow::Folded(_)) = self.atom_rows().get(i) {
                self.show_shared = true;
            }
        } else if areas.bounds.contains(at) {
            let inner_top = areas.bounds.y + 1;
            if at.y == inner_top {
                self.bound = Bound::Lower;
            } else if at.y == inner_top + 1 {
                self.bound = Bound::Upper;
            }
        } else if areas.witness_upper.is_some_and(|r| r.contains(at)) {
            self.bound = Bound::Upper;
            self.focus = Pane::Witness;
        } else if areas.witness_upper.is_some() && areas.witness.contains(at) {
            self.bound = Bound::Lower;
            self.focus = Pane::Witness;
        } else if let Some(p) = areas.pane_at(at) {
            self.focus = p;
        }
    }
}
