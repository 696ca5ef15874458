//! Themes: TOML files of styles and symbols.
//!
//! Colours and modifiers use ratatui's own serde forms (`fg = "light-cyan"`, `"#ff8800"`,
//! `"42"`, `add_modifier = "BOLD | UNDERLINED"`). Every table denies unknown keys, so a typo is
//! an error naming its line instead of a silently ignored style. A theme may leave styles out;
//! they fall back to the bundled dark theme. Meaning is never carried by colour alone: the
//! sides (`R`/`H`) and the bounds (`L`/`U` on the bar, the `MnGD`/`MxGD` labels) are symbols.

use crate::diag::Source;
use ratatui::style::{Color, Modifier, Style};
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;
use unicode_width::UnicodeWidthStr;

/// The bundled themes, by name; the first is the default.
pub const BUNDLED: [(&str, &str); 3] = [
    ("dark", include_str!("../../themes/dark.toml")),
    ("light", include_str!("../../themes/light.toml")),
    (
        "high-contrast",
        include_str!("../../themes/high-contrast.toml"),
    ),
];

/// One style as a theme file writes it.
#[derive(Deserialize, Default, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct StyleSpec {
    fg: Option<Color>,
    bg: Option<Color>,
    add_modifier: Option<Modifier>,
    sub_modifier: Option<Modifier>,
}

impl StyleSpec {
    fn style(self) -> Style {
        let mut s = Style::default();
        if let Some(c) = self.fg {
            s = s.fg(c);
        }
        if let Some(c) = self.bg {
            s = s.bg(c);
        }
        if let Some(m) = self.add_modifier {
            s = s.add_modifier(m);
        }
        if let Some(m) = self.sub_modifier {
            s = s.remove_modifier(m);
        }
        s
    }
}

macro_rules! theme_struct {
    ($(#[$doc:meta])* styles { $($(#[$sdoc:meta])* $s:ident),* $(,)? }
     symbols { $($(#[$ydoc:meta])* $y:ident),* $(,)? }) => {
        #[derive(Deserialize, Default)]
        #[serde(deny_unknown_fields)]
        struct StylesFile { $($s: Option<StyleSpec>,)* }

        #[derive(Deserialize, Default)]
        #[serde(deny_unknown_fields)]
        struct SymbolsFile { $($y: Option<Spanned<String>>,)* }

        /// The styles of every element the explorer draws.
        #[derive(Clone, Debug, PartialEq, Eq)]
        pub struct Styles { $($(#[$sdoc])* pub $s: Style,)* }

        /// The symbols that carry meaning without colour.
        #[derive(Clone, Debug, PartialEq, Eq)]
        pub struct Symbols { $($(#[$ydoc])* pub $y: String,)* }

        fn merge_styles(file: StylesFile, base: Option<&Styles>) -> Result<Styles, String> {
            Ok(Styles { $($s: match (file.$s, base) {
                (Some(s), _) => s.style(),
                (None, Some(b)) => b.$s,
                (None, None) => return Err(format!("missing style `{}`", stringify!($s))),
            },)* })
        }

        /// Every symbol the file gives, by name, with its span in the file.
        fn given_symbols(file: &SymbolsFile) -> Vec<(&'static str, &Spanned<String>)> {
            let mut v = Vec::new();
            $(if let Some(s) = &file.$y { v.push((stringify!($y), s)); })*
            v
        }

        fn merge_symbols(file: SymbolsFile, base: Option<&Symbols>) -> Result<Symbols, String> {
            Ok(Symbols { $($y: match (file.$y, base) {
                (Some(s), _) => s.into_inner(),
                (None, Some(b)) => b.$y.clone(),
                (None, None) => return Err(format!("missing symbol `{}`", stringify!($y))),
            },)* })
        }
    };
}

theme_struct! {
    styles {
        /// Ordinary text and the screen's background.
        text,
        /// Secondary text: hints, counts, folded lines.
        muted,
        /// Pane titles.
        title,
        border,
        /// The border of the pane that has the keyboard.
        border_focus,
        /// The selected line of the focused pane.
        selected,
        /// Key names in hints and help.
        key,
        /// The robot's side: its atoms, plans and the `R` marker.
        robot,
        /// The human's side: its atoms, plans and the `H` marker.
        human,
        /// The lower bound MnGD: its label and its mark on the bar.
        lower,
        /// The upper bound MxGD: its label and its mark on the bar.
        upper,
        /// The gap between the bounds on the bar.
        gap,
        /// The bar outside the bounds.
        track,
        /// A modification that is part of the design.
        on,
        cost,
        /// A value that got better (smaller) since the previous design.
        better,
        /// A value that got worse since the previous design.
        worse,
        /// A finished computation.
        ok,
        /// Computing, or a notice.
        busy,
        error,
        /// The status line.
        status,
        /// Popups (help, explain, pickers).
        popup,
    }
    symbols {
        /// Marks robot-only atoms and the robot's column.
        robot,
        /// Marks human-only atoms and the human's column.
        human,
        /// The lower bound's mark on the bar.
        lower,
        /// The upper bound's mark on the bar.
        upper,
        /// Both bounds on the same cell of the bar.
        both,
        /// The bar between the bounds.
        gap,
        /// The bar outside the bounds.
        track,
        /// A modification in the design.
        on,
        /// A modification not in the design.
        off,
        /// The cursor in a list.
        cursor,
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ThemeFile {
    name: String,
    #[serde(default)]
    styles: StylesFile,
    #[serde(default)]
    symbols: SymbolsFile,
}

/// The columns a symbol must fill: the layout reserves one column for every mark but the
/// checklist's `on`/`off` boxes, which share a width of one to three columns (`[x]`/`[ ]`).
/// An empty or wider symbol would shift or cut every line it is on.
fn symbol_columns(name: &str) -> std::ops::RangeInclusive<usize> {
    match name {
        "on" | "off" => 1..=3,
        _ => 1..=1,
    }
}

/// Each given symbol is as wide as the layout expects (see [`symbol_columns`]), and `on` and
/// `off` are equally wide; an error names the symbol's line and column otherwise.
fn check_symbol_widths(
    origin: &str,
    text: &str,
    file: &SymbolsFile,
    base: Option<&Symbols>,
) -> Result<(), ThemeError> {
    let src = Source::new(origin, text);
    let at = |s: &Spanned<String>, msg: String| {
        let (line, col) = src.line_col(s.span().start as u32);
        let snippet = text.lines().nth(line.saturating_sub(1)).unwrap_or("");
        ThemeError(format!(
            "theme {origin}, line {line}, column {col}: {msg}\n  {line} | {snippet}"
        ))
    };
    let given = given_symbols(file);
    for (name, s) in &given {
        let w = s.get_ref().width();
        let want = symbol_columns(name);
        if !want.contains(&w) {
            let expected = if want.start() == want.end() {
                format!("exactly {} terminal column", want.start())
            } else {
                format!("{} to {} terminal columns", want.start(), want.end())
            };
            return Err(at(
                s,
                format!(
                    "symbol `{name}` = {:?} is {w} columns wide; expected {expected}",
                    s.get_ref()
                ),
            ));
        }
    }
    // `on` and `off` as the theme will have them: given here, or from the base theme.
    let given_width = |n: &str| {
        given
            .iter()
            .find(|(g, _)| *g == n)
            .map(|(_, s)| (s.get_ref().width(), Some(*s)))
    };
    let on = given_width("on").or_else(|| base.map(|b| (b.on.width(), None)));
    let off = given_width("off").or_else(|| base.map(|b| (b.off.width(), None)));
    if let (Some((on_w, on_s)), Some((off_w, off_s))) = (on, off)
        && on_w != off_w
        && let Some(s) = off_s.or(on_s)
    {
        return Err(at(
            s,
            format!(
                "symbols `on` and `off` are {on_w} and {off_w} columns wide; the two must be equally wide"
            ),
        ));
    }
    Ok(())
}

/// A loaded theme.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Theme {
    pub name: String,
    pub styles: Styles,
    pub symbols: Symbols,
}

/// A theme that could not be read, with the file and line it came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ThemeError(pub String);

impl std::fmt::Display for ThemeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ThemeError {}

impl Theme {
    /// Parse a theme's TOML text; `origin` names it in errors. Missing entries come from
    /// `base` (the default theme), or are an error when there is no base.
    pub fn parse(origin: &str, text: &str, base: Option<&Theme>) -> Result<Theme, ThemeError> {
        let file: ThemeFile = toml::from_str(text).map_err(|e| {
            let src = Source::new(origin, text);
            let (line, col) = e
                .span()
                .map_or((1, 1), |r| src.line_col(r.start as u32));
            let mut msg = e.message().trim().to_string();
            if msg.contains("parse Color") {
                let value = e.span().and_then(|r| text.get(r)).unwrap_or("").trim();
                msg = format!(
                    "{value} is not a colour (a name like \"red\" or \"light-blue\", an index \"0\"-\"255\", or \"#rrggbb\")"
                );
            }
            if msg.contains("named flag") || msg.contains("empty flag") {
                msg.push_str(
                    " (modifiers: BOLD, DIM, ITALIC, UNDERLINED, SLOW_BLINK, RAPID_BLINK, REVERSED, HIDDEN, CROSSED_OUT, joined by \" | \")",
                );
            }
            let snippet = text.lines().nth(line.saturating_sub(1)).unwrap_or("");
            ThemeError(format!(
                "theme {origin}, line {line}, column {col}: {msg}\n  {line} | {snippet}"
            ))
        })?;
        check_symbol_widths(origin, text, &file.symbols, base.map(|b| &b.symbols))?;
        let styles = merge_styles(file.styles, base.map(|b| &b.styles))
            .map_err(|m| ThemeError(format!("theme {origin}: {m}")))?;
        let symbols = merge_symbols(file.symbols, base.map(|b| &b.symbols))
            .map_err(|m| ThemeError(format!("theme {origin}: {m}")))?;
        Ok(Theme {
            name: file.name,
            styles,
            symbols,
        })
    }

    /// The bundled default (dark) theme.
    pub fn default_theme() -> Theme {
        // The bundled file is complete and tested; the fallback only guards against a broken
        // build and still draws a usable screen.
        Theme::parse("dark (bundled)", BUNDLED[0].1, None).unwrap_or_else(|_| Theme::plain())
    }

    /// A bundled theme by name.
    pub fn bundled(name: &str) -> Option<Theme> {
        let base = Theme::default_theme();
        BUNDLED
            .iter()
            .find(|(n, _)| *n == name)
            .and_then(|(n, t)| Theme::parse(&format!("{n} (bundled)"), t, Some(&base)).ok())
    }

    /// Every bundled theme, the default first.
    pub fn all_bundled() -> Vec<Theme> {
        BUNDLED
            .iter()
            .filter_map(|(n, _)| Theme::bundled(n))
            .collect()
    }

    /// A theme by bundled name, or from a TOML file.
    pub fn load(name_or_path: &str) -> Result<Theme, ThemeError> {
        if let Some(t) = Theme::bundled(name_or_path) {
            return Ok(t);
        }
        let path = Path::new(name_or_path);
        if !path.exists() {
            let names: Vec<&str> = BUNDLED.iter().map(|(n, _)| *n).collect();
            return Err(ThemeError(format!(
                "no theme `{name_or_path}`: not a bundled theme ({}) and no such file",
                names.join(", ")
            )));
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| ThemeError(format!("cannot read theme {}: {e}", path.display())))?;
        Theme::parse(
            &path.display().to_string(),
            &text,
            Some(&Theme::default_theme()),
        )
    }

    /// The themes `t` cycles through: the chosen one first, then the other bundled ones.
    pub fn cycle_from(first: Theme) -> Vec<Theme> {
        let mut v = vec![first];
        for t in Theme::all_bundled() {
            if t.name != v[0].name {
                v.push(t);
            }
        }
        v
    }

    /// No colours at all; only used if the bundled theme could not be parsed.
    fn plain() -> Theme {
        let s = Style::default();
        let b = s.add_modifier(Modifier::BOLD);
        let sym = |x: &str| x.to_string();
        Theme {
            name: "plain".into(),
            styles: Styles {
                text: s,
                muted: s.add_modifier(Modifier::DIM),
                title: b,
                border: s,
                border_focus: b,
                selected: s.add_modifier(Modifier::REVERSED),
                key: b,
                robot: b,
                human: s.add_modifier(Modifier::UNDERLINED),
                lower: b,
                upper: b,
                gap: s,
                track: s.add_modifier(Modifier::DIM),
                on: b,
                cost: s,
                better: s,
                worse: b,
                ok: s,
                busy: b,
                error: b.fg(Color::Reset),
                status: s.add_modifier(Modifier::REVERSED),
                popup: s,
            },
            symbols: Symbols {
                robot: sym("R"),
                human: sym("H"),
                lower: sym("L"),
                upper: sym("U"),
                both: sym("="),
                gap: sym("="),
                track: sym("-"),
                on: sym("[x]"),
                off: sym("[ ]"),
                cursor: sym(">"),
            },
        }
    }
}
