//! The left column: the modification checklist, the search's suggestions, and the
//! initial-state differences.

use super::layout::{Areas, offset};
use super::{design_label, fit, human_duration, pane_block, style_if};
use crate::design::{NoneReason, Outcome};
use crate::pair::Target;
use crate::tui::app::{App, AtomRow, Pane, SearchState};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

pub fn mods(frame: &mut Frame, app: &App, areas: &Areas) {
    let th = app.theme();
    let (st, sy) = (&th.styles, &th.symbols);
    let pair = app.pair();
    let focused = app.focus() == Pane::Mods;
    let on = app.design().len();
    let title = Line::from(vec![
        Span::styled(" Modifications ", st.title),
        Span::styled(
            format!("{on} of {} on ", pair.modifications.len()),
            st.muted,
        ),
    ]);
    frame.render_widget(pane_block(app, title, focused), areas.mods);
    let list = areas.mods_list;
    let n = pair.modifications.len();
    let first = offset(app.sel_mod, n, list.height);
    let w = list.width as usize;
    let mut lines = Vec::new();
    for (i, m) in pair
        .modifications
        .iter()
        .enumerate()
        .skip(first)
        .take(list.height as usize)
    {
        let is_on = app.design().contains(i as u32);
        let sel = i == app.sel_mod;
        let cursor = if sel { sy.cursor.as_str() } else { " " };
        let num = if i < 9 {
            format!("{}", i + 1)
        } else {
            " ".into()
        };
        let mark = if is_on { &sy.on } else { &sy.off };
        let (tmark, tstyle) = match m.target {
            Target::Both => (" ".to_string(), st.muted),
            Target::Robot => (sy.robot.clone(), st.robot),
            Target::Human => (sy.human.clone(), st.human),
        };
        let cost = format!("{:>3}", m.cost);
        let fixed = 1 + 2 + mark.chars().count() + 1 + 1 + tmark.chars().count() + cost.len();
        let name_w = w.saturating_sub(fixed);
        let row_style = style_if(sel && focused, st.selected, st.text);
        let mut spans = vec![
            Span::styled(cursor.to_string(), style_if(sel, st.key, st.muted)),
            Span::styled(format!("{num:>1} "), st.muted),
            Span::styled(mark.clone(), style_if(is_on, st.on, st.muted)),
            Span::raw(" "),
            Span::styled(fit(&m.name, name_w), style_if(is_on, st.on, st.text)),
            Span::raw(" "),
            Span::styled(tmark, tstyle),
            Span::styled(cost, st.cost),
        ];
        if sel && focused {
            for s in &mut spans {
                s.style = s.style.patch(st.selected);
            }
        }
        lines.push(Line::from(spans).style(row_style));
    }
    if n == 0 {
        lines.push(Line::styled(
            "no candidates: add one on an atom (a / x) or with /",
            st.muted,
        ));
    }
    frame.render_widget(Paragraph::new(lines), list);
    let total = Line::from(vec![
        Span::styled(" design cost ", st.muted),
        Span::styled(format!("{}", pair.design_cost(app.design())), st.cost),
        Span::styled(
            if n > list.height as usize {
                format!("   ({} of {n} shown)", list.height)
            } else {
                String::new()
            },
            st.muted,
        ),
    ]);
    let inner_bottom = Rect::new(list.x, list.y + list.height, list.width, 1);
    if areas.mods.height >= 3 {
        frame.render_widget(Paragraph::new(total), inner_bottom);
    }
}

pub fn found(frame: &mut Frame, app: &App, areas: &Areas) {
    let (Some(area), Some(list)) = (areas.found, areas.found_list) else {
        return;
    };
    let st = &app.theme().styles;
    let sy = &app.theme().symbols;
    let focused = app.focus() == Pane::Suggestions;
    let (l, k) = app.search_limits();
    let title = Line::from(vec![
        Span::styled(" Suggestions ", st.title),
        Span::styled(format!("MnGD ≤ {l}, MxGD ≤ {k} "), st.muted),
    ]);
    frame.render_widget(pane_block(app, title, focused), area);
    let head = Rect::new(list.x, list.y.saturating_sub(1), list.width, 1);
    let mut rows: Vec<Line> = Vec::new();
    let summary: Line = match app.search_state() {
        SearchState::Idle => Line::raw(""),
        SearchState::Running {
            started, progress, ..
        } => {
            let (tried, tau) = progress
                .as_ref()
                .map_or((0, 0), |p| (p.designs_checked, p.budget));
            rows.push(Line::styled("Esc cancels", st.muted));
            Line::styled(
                format!(
                    "searching… {tried} tried · τ = {tau} · {}",
                    human_duration(app.clock.since(*started))
                ),
                st.busy,
            )
        }
        SearchState::Failed(msg) => {
            rows.push(Line::styled("s searches again · Esc closes", st.muted));
            Line::styled(format!("search {msg}"), st.error)
        }
        SearchState::Done { result, .. } => match &result.outcome {
            Outcome::Found { cost, designs } => {
                let first = offset(app.sel_found, designs.len(), list.height);
                for (i, f) in designs
                    .iter()
                    .enumerate()
                    .skip(first)
                    .take(list.height as usize)
                {
                    let sel = i == app.sel_found;
                    let applied = &f.design == app.design();
                    let names = app.pair().design_names(&f.design);
                    let bounds = format!(" L{} U{}", f.lower, f.upper);
                    let w = (list.width as usize).saturating_sub(4 + bounds.len());
                    let mut spans = vec![
                        Span::styled(if sel { sy.cursor.clone() } else { " ".into() }, st.key),
                        Span::styled(if applied { "✓ " } else { "  " }, st.ok),
                        Span::styled(
                            fit(&design_label(&names), w),
                            style_if(applied, st.on, st.text),
                        ),
                        Span::styled(format!(" L{}", f.lower), st.lower),
                        Span::styled(format!(" U{}", f.upper), st.upper),
                    ];
                    if sel && focused {
                        for s in &mut spans {
                            s.style = s.style.patch(st.selected);
                        }
                    }
                    rows.push(Line::from(spans));
                }
                Line::from(vec![
                    Span::styled(format!("cost {cost}"), st.cost),
                    Span::styled(
                        format!(
                            " · {} design{} · {} checked",
                            designs.len(),
                            if designs.len() == 1 { "" } else { "s" },
                            result.designs_checked,
                        ),
                        st.muted,
                    ),
                ])
            }
            Outcome::None(reason) => {
                rows.push(Line::styled(
                    match reason {
                        NoneReason::Bounds => "some designs give both a plan; none within limits",
                        NoneReason::Unsolvable => "no subset gives both models a plan",
                    },
                    st.muted,
                ));
                Line::styled(
                    format!("no design qualifies ({} checked)", result.designs_checked),
                    st.error,
                )
            }
        },
    };
    frame.render_widget(Paragraph::new(summary), head);
    frame.render_widget(Paragraph::new(rows), list);
}

pub fn atoms(frame: &mut Frame, app: &App, areas: &Areas) {
    let th = app.theme();
    let (st, sy) = (&th.styles, &th.symbols);
    let focused = app.focus() == Pane::Atoms;
    let rows = app.atom_rows();
    let differ = rows
        .iter()
        .filter(|r| matches!(r, AtomRow::RobotOnly(_) | AtomRow::HumanOnly(_)))
        .count();
    let title = Line::from(vec![
        Span::styled(" Initial states ", st.title),
        Span::styled(
            if differ == 0 {
                "alike ".to_string()
            } else {
                format!("{differ} differ ")
            },
            st.muted,
        ),
    ]);
    frame.render_widget(pane_block(app, title, focused), areas.atoms);
    let list = areas.atoms_list;
    let table = &app.pair().grounding.table;
    let first = offset(app.sel_atom, rows.len(), list.height);
    let mut lines = Vec::new();
    for (i, row) in rows
        .iter()
        .enumerate()
        .skip(first)
        .take(list.height as usize)
    {
        let sel = i == app.sel_atom;
        let cursor = Span::styled(if sel { sy.cursor.clone() } else { " ".into() }, st.key);
        let mut spans = vec![cursor];
        match row {
            AtomRow::Folded(n) => spans.push(Span::styled(
                format!(
                    "  {n} shared atom{} folded (z shows)",
                    if *n == 1 { "" } else { "s" }
                ),
                st.muted,
            )),
            _ => {
                let atom = row.atom().unwrap_or(0);
                let (mark, side_style) = match row {
                    AtomRow::RobotOnly(_) => (sy.robot.clone(), st.robot),
                    AtomRow::HumanOnly(_) => (sy.human.clone(), st.human),
                    _ => ("=".to_string(), st.muted),
                };
                spans.push(Span::styled(mark, side_style));
                spans.push(Span::raw(" "));
                spans.push(Span::styled(
                    table.names.get(atom as usize).cloned().unwrap_or_default(),
                    if matches!(row, AtomRow::Shared(_)) {
                        st.text
                    } else {
                        side_style
                    },
                ));
                for &(m, add) in app.info.touches.get(atom as usize).into_iter().flatten() {
                    let Some(md) = app.pair().modifications.get(m as usize) else {
                        continue;
                    };
                    let on = app.design().contains(m);
                    spans.push(Span::styled(
                        format!("  {}{}", if add { "+" } else { "−" }, md.name),
                        style_if(on, st.on, st.muted),
                    ));
                }
            }
        }
        if sel && focused {
            for s in &mut spans {
                s.style = s.style.patch(st.selected);
            }
        }
        lines.push(Line::from(spans));
    }
    if rows.is_empty() {
        lines.push(Line::styled("both initial states are empty", st.muted));
    }
    frame.render_widget(Paragraph::new(lines), list);
}

/// On tall screens: what the selected modification does.
pub fn details(frame: &mut Frame, app: &App, area: Rect) {
    let th = app.theme();
    let (st, sy) = (&th.styles, &th.symbols);
    let pair = app.pair();
    let Some(m) = pair.modifications.get(app.sel_mod) else {
        frame.render_widget(
            pane_block(app, Line::styled(" Details ", st.title), false),
            area,
        );
        return;
    };
    let title = Line::from(vec![
        Span::styled(" Details ", st.title),
        Span::styled(format!("{} ", m.name), st.muted),
    ]);
    frame.render_widget(pane_block(app, title, false), area);
    let inner = Rect::new(
        area.x + 1,
        area.y + 1,
        area.width.saturating_sub(2),
        area.height.saturating_sub(2),
    );
    let table = &pair.grounding.table;
    let names = |v: &[u32]| -> String {
        v.iter()
            .map(|&a| table.name(a))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let (whom, wstyle, wsym) = match m.target {
        Target::Both => ("both models", st.text, String::new()),
        Target::Robot => ("the robot's model only", st.robot, format!("{} ", sy.robot)),
        Target::Human => ("the human's model only", st.human, format!("{} ", sy.human)),
    };
    let mut lines = vec![Line::from(vec![
        Span::styled(wsym, wstyle),
        Span::styled(format!("changes {whom}"), wstyle),
        Span::styled(format!(" · cost {}", m.cost), st.cost),
    ])];
    if !m.add.is_empty() {
        lines.push(Line::from(vec![
            Span::styled("adds ", st.muted),
            Span::raw(names(&m.add)),
        ]));
    }
    if !m.remove.is_empty() {
        lines.push(Line::from(vec![
            Span::styled("removes ", st.muted),
            Span::raw(names(&m.remove)),
        ]));
    }
    if let Some(d) = &m.description {
        lines.push(Line::styled(d.clone(), st.muted));
    }
    frame.render_widget(
        Paragraph::new(lines).wrap(ratatui::widgets::Wrap { trim: true }),
        inner,
    );
}
