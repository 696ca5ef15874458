//! The right column: both bounds with the previous design's values and a bar from 0 to |F|,
//! and the witness of the selected bound.

use super::{pane_block, style_if};
use crate::engine::{Bounds, Status, Witness};
use crate::tui::app::{App, Bound, Pane};
use crate::tui::theme::Theme;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

fn values(b: &Bounds) -> Option<(usize, usize)> {
    Some((b.lower_value()?, b.upper_value()?))
}

pub fn bounds(frame: &mut Frame, app: &App, area: Rect) {
    let th = app.theme();
    let st = &th.styles;
    let current = app.computed();
    let stale = current.is_some_and(|c| c.design != *app.design() || c.epoch != app.epoch)
        || app.is_computing_bounds();
    let fluents = app.pair().grounding.table.len();
    let mut title = vec![
        Span::styled(" Bounds ", st.title),
        Span::styled(format!("|F| = {fluents} "), st.muted),
    ];
    if app.plans() != crate::engine::PlanSet::All {
        title.push(Span::styled(
            format!("· {} ", crate::tui::app::plans_label(app.plans())),
            st.busy,
        ));
    }
    if stale {
        title.push(Span::styled("computing… ", st.busy));
    }
    frame.render_widget(pane_block(app, Line::from(title), false), area);
    let inner = Rect::new(
        area.x + 1,
        area.y + 1,
        area.width.saturating_sub(2),
        area.height.saturating_sub(2),
    );
    let prev = app
        .previous()
        .and_then(|p| p.result.as_ref().ok())
        .and_then(values);
    let mut lines: Vec<Line> = Vec::new();
    match current.map(|c| &c.result) {
        None => lines.push(Line::styled("computing…", st.busy)),
        Some(Err(e)) => {
            lines.push(Line::styled("the bounds could not be computed:", st.error));
            lines.push(Line::styled(e.to_string(), st.error));
        }
        Some(Ok(b)) => match values(b) {
            Some((lo, hi)) => {
                let sel = app.bound;
                lines.push(value_line(
                    th,
                    sel == Bound::Lower,
                    "MnGD",
                    "lower",
                    lo,
                    prev.map(|p| p.0),
                    st.lower,
                ));
                lines.push(value_line(
                    th,
                    sel == Bound::Upper,
                    "MxGD",
                    "upper",
                    hi,
                    prev.map(|p| p.1),
                    st.upper,
                ));
                lines.push(value_line(
                    th,
                    false,
                    "gap ",
                    "     ",
                    hi - lo,
                    prev.map(|p| p.1 - p.0),
                    st.gap,
                ));
                lines.push(bar(th, lo, hi, fluents, inner.width as usize));
            }
            None => {
                let why = match b.status {
                    Status::HumanUnsolvable => "the human's model has no plan",
                    Status::RobotUnsolvable => "the robot's model has no plan",
                    Status::BothUnsolvable => "neither model has a plan",
                    Status::Ok => "",
                };
                for (label, word, style) in
                    [("MnGD", "lower", st.lower), ("MxGD", "upper", st.upper)]
                {
                    lines.push(Line::from(vec![
                        Span::raw("  "),
                        Span::styled(format!("{label} ({word})"), style),
                        Span::styled("   —  undefined", st.muted),
                    ]));
                }
                lines.push(Line::styled(format!("  {why}"), st.error));
                lines.push(Line::styled("  s finds designs that fix it", st.muted));
            }
        },
    }
    frame.render_widget(Paragraph::new(lines), inner);
}

/// `▸ MnGD (lower)   1   was 5 ↓`
fn value_line<'a>(
    th: &Theme,
    selected: bool,
    label: &str,
    word: &str,
    v: usize,
    prev: Option<usize>,
    style: Style,
) -> Line<'a> {
    let st = &th.styles;
    let mut spans = vec![
        Span::styled(
            if selected {
                th.symbols.cursor.clone()
            } else {
                " ".into()
            },
            st.key,
        ),
        Span::raw(" "),
        Span::styled(label.to_string(), style),
        Span::styled(
            if word.trim().is_empty() {
                "        ".to_string()
            } else {
                format!(" ({word})")
            },
            st.muted,
        ),
        Span::styled(format!(" {v:>3}"), style),
    ];
    if let Some(p) = prev {
        let (arrow, s) = match v.cmp(&p) {
            std::cmp::Ordering::Less => (" ↓", st.better),
            std::cmp::Ordering::Greater => (" ↑", st.worse),
            std::cmp::Ordering::Equal => ("", st.muted),
        };
        spans.push(Span::styled(format!("   was {p:>2}"), st.muted));
        spans.push(Span::styled(arrow, s));
    }
    Line::from(spans)
}

/// `0 ──L━━━━━━━U──── 10`: the bounds on a bar from 0 to |F|.
fn bar<'a>(th: &Theme, lo: usize, hi: usize, fluents: usize, width: usize) -> Line<'a> {
    let (st, sy) = (&th.styles, &th.symbols);
    let right = format!(" {fluents}");
    let n = width.saturating_sub(3 + right.len()).max(2);
    let f = fluents.max(1);
    let pos = |v: usize| (v.min(f) * (n - 1) + f / 2) / f;
    let (pl, pu) = (pos(lo), pos(hi));
    let mut spans = vec![Span::styled(" 0 ", st.muted)];
    for i in 0..n {
        let (sym, style) = if i == pl && i == pu {
            (&sy.both, st.upper.patch(st.lower))
        } else if i == pl {
            (&sy.lower, st.lower)
        } else if i == pu {
            (&sy.upper, st.upper)
        } else if i > pl && i < pu {
            (&sy.gap, st.gap)
        } else {
            (&sy.track, st.track)
        };
        spans.push(Span::styled(sym.clone(), style));
    }
    spans.push(Span::styled(right, st.muted));
    Line::from(spans)
}

/// The witness of `bound`; with `both` shown, the selected one's border is highlighted.
pub fn witness(frame: &mut Frame, app: &App, area: Rect, bound: Bound, both: bool) {
    if area.height < 3 {
        return;
    }
    let th = app.theme();
    let (st, sy) = (&th.styles, &th.symbols);
    let b = app
        .computed()
        .and_then(|c| c.result.as_ref().ok())
        .filter(|b| b.status == Status::Ok);
    let (label, w) = match (bound, b) {
        (Bound::Lower, Some(b)) => ("MnGD (lower)", b.lower.as_ref()),
        (Bound::Upper, Some(b)) => ("MxGD (upper)", b.upper.as_ref()),
        (Bound::Lower, None) => ("MnGD (lower)", None),
        (Bound::Upper, None) => ("MxGD (upper)", None),
    };
    let bound_style = style_if(bound == Bound::Lower, st.lower, st.upper);
    let mut title = vec![
        Span::styled(" Witness of ", st.title),
        Span::styled(label, bound_style),
    ];
    if let Some(w) = w {
        title.push(Span::styled(format!(": {} differ ", w.value), st.muted));
    }
    let full = app.focus() == Pane::Witness && bound == app.bound;
    let mut block = pane_block(app, Line::from(title), bound == app.bound && (both || full));
    if !both {
        block = block.title_bottom(
            Line::from(vec![
                Span::styled(" b ", st.key),
                Span::styled("other bound ", st.muted),
            ])
            .right_aligned(),
        );
    }
    frame.render_widget(block, area);
    let inner = Rect::new(
        area.x + 1,
        area.y + 1,
        area.width.saturating_sub(2),
        area.height.saturating_sub(2),
    );
    let Some(w) = w else {
        frame.render_widget(
            Paragraph::new(Line::styled(
                "no witness: the bounds are undefined for this design",
                st.muted,
            ))
            .wrap(ratatui::widgets::Wrap { trim: true }),
            inner,
        );
        return;
    };
    let text = WitnessText::of(app, w, inner.width);
    let h = inner.height as usize;
    if !full && text.lines() > h {
        let hint = Line::from(vec![
            Span::styled(" Tab ", st.key),
            Span::styled("shows all ", st.muted),
        ]);
        let bottom = Rect::new(area.x + 1, area.bottom() - 1, 16.min(area.width), 1);
        frame.render_widget(Paragraph::new(hint), bottom);
    }
    let (need_atoms, need_plans) = (text.atom_rows(), text.plan_rows());
    let (atoms_rows, plan_rows) = if full || need_atoms + 1 + need_plans <= h {
        (need_atoms, need_plans)
    } else {
        let a = (h.saturating_sub(1) * need_atoms / (need_atoms + need_plans)).max(2);
        (a.min(h), h.saturating_sub(a + 1))
    };
    let scroll = if full {
        app.witness_scroll.min(text.lines().saturating_sub(h))
    } else {
        0
    };
    let col = text.col;
    let left = Rect::new(inner.x, inner.y, col, inner.height);
    let right = Rect::new(
        inner.x + col,
        inner.y,
        inner.width.saturating_sub(col),
        inner.height,
    );
    let tw = text.width;
    for (side_rect, sym, side_style, head, atoms, plan_head, plan) in [
        (
            left,
            &sy.human,
            st.human,
            "human only",
            &text.h_atoms,
            "human's plan",
            &text.h_steps,
        ),
        (
            right,
            &sy.robot,
            st.robot,
            "robot only",
            &text.r_atoms,
            "robot's plan",
            &text.r_steps,
        ),
    ] {
        let mut lines = vec![Line::from(vec![
            Span::styled(format!("{sym} "), side_style),
            Span::styled(format!("{head} ({})", atoms.len()), st.title),
        ])];
        lines.extend(clip_list(atoms, atoms_rows - 1, tw, side_style, st.muted));
        while lines.len() < atoms_rows {
            lines.push(Line::raw(""));
        }
        if plan_rows > 0 {
            lines.push(Line::raw(""));
            lines.push(Line::from(vec![
                Span::styled(format!("{sym} "), side_style),
                Span::styled(format!("{plan_head} ({})", plan.len()), st.title),
            ]));
            if plan.is_empty() {
                lines.push(Line::styled("(empty: starts in a goal state)", st.muted));
            } else {
                lines.extend(clip_list(plan, plan_rows - 1, tw, st.text, st.muted));
            }
        }
        frame.render_widget(
            Paragraph::new(lines).scroll((scroll.min(u16::MAX as usize) as u16, 0)),
            side_rect,
        );
    }
}

/// The witness's text laid out in two columns of a given width.
struct WitnessText {
    col: u16,
    /// Text columns per side (one less than the column, for a gap).
    width: usize,
    h_atoms: Vec<String>,
    r_atoms: Vec<String>,
    h_steps: Vec<String>,
    r_steps: Vec<String>,
}

impl WitnessText {
    fn of(app: &App, w: &Witness, inner_width: u16) -> WitnessText {
        let col = (inner_width / 2).max(2);
        let table = &app.pair().grounding.table;
        let names = |v: &[u32]| -> Vec<String> {
            v.iter()
                .map(|&a| table.names.get(a as usize).cloned().unwrap_or_default())
                .collect()
        };
        let steps = |v: &[String]| -> Vec<String> {
            v.iter()
                .enumerate()
                .map(|(i, a)| format!("{:>2} {a}", i + 1))
                .collect()
        };
        WitnessText {
            col,
            width: col as usize - 1,
            h_atoms: names(&w.human_only),
            r_atoms: names(&w.robot_only),
            h_steps: steps(&w.human_plan),
            r_steps: steps(&w.robot_plan),
        }
    }
    fn rows_of(&self, v: &[String]) -> usize {
        v.iter().map(|s| wrap(s, self.width).len()).sum()
    }
    fn atom_rows(&self) -> usize {
        1 + self.rows_of(&self.h_atoms).max(self.rows_of(&self.r_atoms))
    }
    fn plan_rows(&self) -> usize {
        1 + self
            .rows_of(&self.h_steps)
            .max(self.rows_of(&self.r_steps))
            .max(1)
    }
    /// Lines of the whole witness, unclipped.
    fn lines(&self) -> usize {
        self.atom_rows() + 1 + self.plan_rows()
    }
}

/// How far the selected witness can scroll in a pane of `area` (for clamping the scroll).
pub fn max_scroll(app: &App, area: Rect) -> usize {
    let w = app.bounds().and_then(|b| match app.bound {
        Bound::Lower => b.lower.as_ref(),
        Bound::Upper => b.upper.as_ref(),
    });
    match w {
        Some(w) => WitnessText::of(app, w, area.width.saturating_sub(2))
            .lines()
            .saturating_sub(area.height.saturating_sub(2) as usize),
        None => 0,
    }
}

/// Split `s` into lines of at most `w` columns, at spaces where possible; continuation
/// lines are indented so a wrapped plan step still reads as one.
fn wrap(s: &str, w: usize) -> Vec<String> {
    let w = w.max(4);
    let mut out: Vec<String> = Vec::new();
    let mut cur = String::new();
    for word in s.split(' ') {
        let indent = if out.is_empty() { 0 } else { 3 };
        let len = cur.chars().count();
        if len > 0 && len + 1 + word.chars().count() > w - indent {
            out.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(word);
        let indent = if out.is_empty() { 0 } else { 3 };
        while cur.chars().count() > w - indent {
            let head: String = cur.chars().take(w - indent).collect();
            cur = cur.chars().skip(w - indent).collect();
            out.push(head);
        }
    }
    if !cur.is_empty() || out.is_empty() {
        out.push(cur);
    }
    out.into_iter()
        .enumerate()
        .map(|(i, l)| if i == 0 { l } else { format!("   {l}") })
        .collect()
}

/// At most `rows` lines of `items`, each wrapped to `width`; when not all fit, the last line
/// says how many items were left out.
fn clip_list<'a>(
    items: &[String],
    rows: usize,
    width: usize,
    style: Style,
    muted: Style,
) -> Vec<Line<'a>> {
    let w = width;
    let wrapped: Vec<Vec<String>> = items.iter().map(|s| wrap(s, w)).collect();
    let total: usize = wrapped.iter().map(Vec::len).sum();
    let mut v: Vec<Line> = Vec::new();
    if total <= rows {
        for l in wrapped.into_iter().flatten() {
            v.push(Line::styled(l, style));
        }
        return v;
    }
    if rows == 0 {
        return v;
    }
    let mut shown = 0;
    for item in &wrapped {
        if v.len() + item.len() > rows - 1 {
            break;
        }
        v.extend(item.iter().map(|l| Line::styled(l.clone(), style)));
        shown += 1;
    }
    v.push(Line::styled(
        format!("… {} more", items.len() - shown),
        muted,
    ));
    v
}
