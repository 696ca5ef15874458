//! Where each pane goes, as a pure function of the screen size and the state, so drawing and
//! mouse hit-testing always agree.

use crate::design::Outcome;
use crate::tui::app::{App, Pane, SearchState};
use ratatui::layout::{Position, Rect};

/// Below this the layout cannot show the panes; the screen says so instead.
pub const MIN_WIDTH: u16 = 60;
pub const MIN_HEIGHT: u16 = 16;

/// Rows of the header above the panes.
const HEADER: u16 = 2;
/// Height of the bounds pane: four lines inside the border.
const BOUNDS: u16 = 6;
/// From this body height on, both witnesses and the details pane are shown.
const TALL: u16 = 30;
const DETAILS: u16 = 6;

#[derive(Clone, Copy, Debug, Default)]
pub struct Areas {
    pub too_small: bool,
    pub header: Rect,
    pub mods: Rect,
    /// The list inside the modifications pane (without its total-cost line).
    pub mods_list: Rect,
    pub found: Option<Rect>,
    pub found_list: Option<Rect>,
    pub atoms: Rect,
    pub atoms_list: Rect,
    pub bounds: Rect,
    /// The witness of the selected bound; on a tall screen the lower bound's.
    pub witness: Rect,
    /// On a tall screen, the upper bound's witness below the lower one's.
    pub witness_upper: Option<Rect>,
    /// On a tall screen, details of the selected modification.
    pub details: Option<Rect>,
    pub diagnostics: Option<Rect>,
    pub status: Rect,
}

fn inner(r: Rect) -> Rect {
    Rect::new(
        r.x.saturating_add(1),
        r.y.saturating_add(1),
        r.width.saturating_sub(2),
        r.height.saturating_sub(2),
    )
}

impl Areas {
    pub fn compute(area: Rect, app: &App) -> Areas {
        if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
            return Areas {
                too_small: true,
                ..Areas::default()
            };
        }
        let header = Rect::new(area.x, area.y, area.width, HEADER);
        let status = Rect::new(area.x, area.bottom() - 1, area.width, 1);
        let body_y = area.y + HEADER;
        let body_h = area.height - HEADER - 1;
        let left_w = (area.width * 9 / 20).clamp(28, 60);
        let right_w = area.width - left_w;
        let (lx, rx) = (area.x, area.x + left_w);

        // Left column: modifications, suggestions (after a search), initial states.
        let n_mods = app.pair().modifications.len() as u16;
        let found_lines = match app.search_state() {
            SearchState::Idle => None,
            SearchState::Done { result, .. } => Some(match &result.outcome {
                Outcome::Found { designs, .. } => 1 + designs.len() as u16,
                Outcome::None(_) => 2,
            }),
            _ => Some(2),
        };
        let mut mods_h = (n_mods + 3).min((body_h * 45 / 100).max(4));
        let mut found_h = found_lines.map_or(0, |n| (n + 2).min((body_h * 30 / 100).max(4)));
        if body_h < mods_h + found_h + 3 {
            mods_h = mods_h.min(body_h.saturating_sub(found_h + 3)).max(3);
            found_h = found_h.min(body_h.saturating_sub(mods_h + 3));
        }
        let tall = body_h >= TALL;
        let details_h = if tall { DETAILS } else { 0 };
        let atoms_h = body_h.saturating_sub(mods_h + found_h + details_h);
        let details = tall.then(|| Rect::new(lx, body_y + body_h - details_h, left_w, details_h));
        let mods = Rect::new(lx, body_y, left_w, mods_h);
        let mi = inner(mods);
        let mods_list = Rect::new(mi.x, mi.y, mi.width, mi.height.saturating_sub(1));
        let found = found_lines.map(|_| Rect::new(lx, body_y + mods_h, left_w, found_h));
        let found_list = found.map(|f| {
            let i = inner(f);
            Rect::new(i.x, i.y + 1, i.width, i.height.saturating_sub(1))
        });
        let atoms = Rect::new(lx, body_y + mods_h + found_h, left_w, atoms_h);

        // Right column: bounds, then the witness (shared with diagnostics after a failed
        // reload).
        let bounds = Rect::new(rx, body_y, right_w, BOUNDS.min(body_h));
        let rest_y = body_y + bounds.height;
        let rest_h = body_h - bounds.height;
        let (witness, witness_upper, diagnostics) = if app.diagnostics().is_some() {
            let diag_h = (rest_h / 2).max(6).min(rest_h);
            (
                Rect::new(rx, rest_y, right_w, rest_h - diag_h),
                None,
                Some(Rect::new(rx, rest_y + rest_h - diag_h, right_w, diag_h)),
            )
        } else if tall {
            let half = rest_h / 2;
            (
                Rect::new(rx, rest_y, right_w, half),
                Some(Rect::new(rx, rest_y + half, right_w, rest_h - half)),
                None,
            )
        } else {
            (Rect::new(rx, rest_y, right_w, rest_h), None, None)
        };
        Areas {
            too_small: false,
            header,
            mods,
            mods_list,
            found,
            found_list,
            atoms,
            atoms_list: inner(atoms),
            bounds,
            witness,
            witness_upper,
            details,
            diagnostics,
            status,
        }
    }

    /// The focusable pane under a position.
    pub fn pane_at(&self, at: Position) -> Option<Pane> {
        if self.mods.contains(at) {
            Some(Pane::Mods)
        } else if self.found.is_some_and(|f| f.contains(at)) {
            Some(Pane::Suggestions)
        } else if self.atoms.contains(at) {
            Some(Pane::Atoms)
        } else if self.witness.contains(at) || self.witness_upper.is_some_and(|w| w.contains(at)) {
            Some(Pane::Witness)
        } else {
            None
        }
    }
}

/// The first row a list shows so that `sel` is visible.
pub fn offset(sel: usize, len: usize, height: u16) -> usize {
    let h = height as usize;
    if h == 0 || len <= h {
        0
    } else {
        sel.saturating_sub(h - 1).min(len - h)
    }
}

/// The list index under a position, if it is on one of the list's rows.
pub fn row_at(list: Rect, at: Position, sel: usize, len: usize) -> Option<usize> {
    if !list.contains(at) {
        return None;
    }
    let i = offset(sel, len, list.height) + (at.y - list.y) as usize;
    (i < len).then_some(i)
}
