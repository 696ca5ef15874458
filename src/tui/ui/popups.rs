//! Popups (help, explain, atom search, new candidate, write) and the diagnostics panel.

use super::fit;
use crate::ground::Side;
use crate::pair::Target;
use crate::tui::app::{App, CANDIDATE_KINDS, Overlay};
use crate::tui::explain;
use crate::tui::keys::BINDINGS;
use crate::tui::source::short_path;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph, Wrap};

/// A centred rectangle of at most `w`×`h`.
pub(super) fn centered(area: Rect, w: u16, h: u16) -> Rect {
    let w = w.min(area.width);
    let h = h.min(area.height);
    Rect::new(
        area.x + (area.width - w) / 2,
        area.y + (area.height - h) / 2,
        w,
        h,
    )
}

/// A bordered popup over the screen: its title, the hint at its foot; returns its inside.
pub(super) fn popup<'a>(
    frame: &mut Frame,
    app: &App,
    rect: Rect,
    title: &'a str,
    hint: &'a str,
) -> Rect {
    let st = &app.theme().styles;
    frame.render_widget(Clear, rect);
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(st.border_focus)
        .style(st.popup)
        .title(Line::styled(format!(" {title} "), st.title))
        .title_bottom(Line::styled(format!(" {hint} "), st.muted));
    let inner = block.inner(rect);
    frame.render_widget(block, rect);
    inner
}

pub fn overlay(frame: &mut Frame, app: &App, area: Rect) {
    let Some(ov) = app.overlay() else {
        return;
    };
    let st = &app.theme().styles;
    match ov {
        Overlay::Frontier { sel } => super::frontier::overlay(frame, app, area, *sel),
        Overlay::Help { scroll } => {
            let rect = centered(area, 76, area.height.saturating_sub(2));
            let inner = popup(frame, app, rect, "Keys", "↑↓ scroll · Esc closes");
            let mut lines = Vec::new();
            for b in BINDINGS {
                lines.push(Line::from(vec![
                    Span::styled(format!(" {:<8}", b.label), st.key),
                    Span::raw(b.help),
                ]));
            }
            lines.push(Line::raw(""));
            lines.push(Line::styled(" Mouse", st.title));
            lines.push(Line::raw(
                " click a modification to toggle it, a suggestion to apply it, an atom to select it; the wheel scrolls",
            ));
            lines.push(Line::raw(""));
            lines.push(Line::styled(" In popups", st.title));
            lines.push(Line::raw(
                " Esc closes · Enter confirms · ↑↓ choose · typing edits the text",
            ));
            lines.push(Line::raw(""));
            lines.push(Line::styled(" Marks", st.title));
            let sy = &app.theme().symbols;
            lines.push(Line::from(vec![
                Span::raw(" "),
                Span::styled(sy.robot.clone(), st.robot),
                Span::raw(" the robot's side   "),
                Span::styled(sy.human.clone(), st.human),
                Span::raw(" the human's side   "),
                Span::styled(sy.lower.clone(), st.lower),
                Span::raw(" MnGD on the bar   "),
                Span::styled(sy.upper.clone(), st.upper),
                Span::raw(" MxGD on the bar"),
            ]));
            lines.push(Line::raw(
                " +name / −name: the modification adds / removes the atom",
            ));
            frame.render_widget(
                Paragraph::new(lines)
                    .wrap(Wrap { trim: false })
                    .scroll((*scroll, 0)),
                inner,
            );
        }
        Overlay::Explain { scroll } => {
            let rect = centered(area, 84, area.height.saturating_sub(2));
            let inner = popup(
                frame,
                app,
                rect,
                "What the numbers mean",
                "↑↓ scroll · Esc closes",
            );
            let mut lines = Vec::new();
            for (head, text) in explain::paragraphs(app) {
                lines.push(Line::styled(head, st.title));
                lines.push(Line::raw(text));
                lines.push(Line::raw(""));
            }
            frame.render_widget(
                Paragraph::new(lines)
                    .wrap(Wrap { trim: true })
                    .scroll((*scroll, 0)),
                inner,
            );
        }
        Overlay::Find { query, sel } => {
            let rect = centered(area, 70, area.height.saturating_sub(4));
            let inner = popup(
                frame,
                app,
                rect,
                "Find an atom of F",
                "type to filter · ↑↓ · Enter: new candidate · Esc",
            );
            let found = app.find_atoms(query);
            let table = &app.pair().grounding.table;
            let mut lines = vec![
                Line::from(vec![
                    Span::styled("/ ", st.key),
                    Span::raw(query.clone()),
                    Span::styled("▏", st.key),
                ]),
                Line::styled(
                    format!("{} of {} atoms match", found.len(), table.len()),
                    st.muted,
                ),
            ];
            let rows = inner.height.saturating_sub(2);
            let sel = (*sel).min(found.len().saturating_sub(1));
            let first = super::layout::offset(sel, found.len(), rows);
            for (i, &a) in found.iter().enumerate().skip(first).take(rows as usize) {
                let style = if i == sel { st.selected } else { st.text };
                lines.push(Line::styled(
                    format!(
                        " {}",
                        fit(table.name(a), inner.width.saturating_sub(2) as usize)
                    ),
                    style,
                ));
            }
            frame.render_widget(Paragraph::new(lines), inner);
        }
        Overlay::NewCandidate { atom, sel } => {
            let rect = centered(area, 64, 14);
            let inner = popup(
                frame,
                app,
                rect,
                "New candidate modification",
                "1-6 or ↑↓ Enter · Esc",
            );
            let pair = app.pair();
            let name = pair
                .grounding
                .table
                .names
                .get(*atom as usize)
                .cloned()
                .unwrap_or_default();
            let has = |side| pair.initial_state(side, app.design()).contains(atom);
            let now = format!(
                "now: the robot's initial state {} it, the human's {}",
                if has(Side::Robot) { "has" } else { "lacks" },
                if has(Side::Human) { "has" } else { "lacks" }
            );
            let mut lines = vec![
                Line::styled(name.clone(), st.title),
                Line::styled(now, st.muted),
                Line::raw(""),
            ];
            for (i, (add, target)) in CANDIDATE_KINDS.iter().enumerate() {
                let verb = if *add { "add it" } else { "remove it" };
                let whom = match target {
                    Target::Both => "for both (the environment changes)",
                    Target::Robot => "in the robot's model only",
                    Target::Human => "in the human's model only (tell the human)",
                };
                let style = if i == *sel { st.selected } else { st.text };
                lines.push(Line::styled(format!(" {} {verb} {whom}", i + 1), style));
            }
            frame.render_widget(Paragraph::new(lines), inner);
        }
        Overlay::Write {
            path,
            confirm,
            changes,
            error,
        } => {
            let rect = centered(area, 74, 12);
            let hint = if confirm.is_empty() {
                "Enter writes · Esc cancels"
            } else {
                "y writes · n goes back"
            };
            let inner = popup(frame, app, rect, "Write manifest", hint);
            let mut lines = vec![
                Line::from(vec![
                    Span::styled("to: ", st.muted),
                    Span::raw(path.clone()),
                    Span::styled("▏", st.key),
                ]),
                Line::styled(
                    "The design goes in its header comment (with the command that checks it);",
                    st.muted,
                ),
                Line::styled(
                    "new candidates become [[modification]] entries. The write is atomic.",
                    st.muted,
                ),
            ];
            if app.source.is_embedded() {
                lines.push(Line::styled(
                    "The bundled sample's PDDL files are written beside it.",
                    st.muted,
                ));
            }
            if !confirm.is_empty() {
                lines.push(Line::raw(""));
                if let Some(c) = changes {
                    lines.push(Line::styled(
                        format!("{path} exists: w {c}; the rest, comments included, stays."),
                        st.error,
                    ));
                }
                let others: Vec<_> = confirm
                    .iter()
                    .filter(|p| {
                        changes.is_none() || p.as_path() != std::path::Path::new(path.trim())
                    })
                    .collect();
                if !others.is_empty() {
                    lines.push(Line::styled(
                        "These files exist and would be replaced:",
                        st.error,
                    ));
                    for p in others {
                        lines.push(Line::raw(format!("  {}", p.display())));
                    }
                }
                lines.push(Line::styled("y to write, n to cancel", st.error));
            }
            if let Some(e) = error {
                lines.push(Line::styled(e.clone(), st.error));
            }
            frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), inner);
        }
        Overlay::Restore(r) => {
            let rect = centered(area, 74, 10);
            let inner = popup(frame, app, rect, "Unwritten work", "y restore · n discard");
            let when = crate::tui::recovery::utc_label(r.saved_at);
            let mut lines = vec![
                Line::styled(
                    format!("Restore the unwritten design from {when}?"),
                    st.title,
                ),
                Line::raw(format!("  design: {}", super::design_label(&r.design))),
            ];
            if !r.candidates.is_empty() {
                let names: Vec<&str> = r.candidates.iter().map(|c| c.name.as_str()).collect();
                lines.push(Line::raw(format!("  new candidates: {}", names.join(", "))));
            }
            lines.push(Line::raw(""));
            lines.push(Line::from(vec![
                Span::styled("y", st.key),
                Span::raw(" restore · "),
                Span::styled("n", st.key),
                Span::raw(" discard (deletes the recovery file)"),
            ]));
            frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), inner);
        }
    }
}

/// The panel of a failed reload: every diagnostic with its file, line and column.
pub fn diagnostics(frame: &mut Frame, app: &App, area: Rect) {
    let Some(d) = app.diagnostics() else {
        return;
    };
    let st = &app.theme().styles;
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(st.error)
        .title(Line::styled(
            " Reload failed: the last good pair stays loaded ",
            st.error,
        ));
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let mut lines = Vec::new();
    for diag in &d.0 {
        let text = match diag.position() {
            Some((path, line, col)) => format!(
                "{}:{line}:{col}: {}",
                short_path(&path, &app.pair().files),
                diag.message
            ),
            None => diag.message.clone(),
        };
        lines.push(Line::styled(text, st.error));
    }
    lines.push(Line::raw(""));
    for l in d.render(false).lines() {
        lines.push(Line::styled(l.to_string(), st.text));
    }
    frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), inner);
}
