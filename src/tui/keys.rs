//! The key map: one table both the dispatcher and the help screen read, so the help can never
//! list a key that does nothing or miss one that does something.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// What a key on the main screen asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    Up,
    Down,
    PageUp,
    PageDown,
    NextPane,
    PrevPane,
    Toggle,
    /// Toggle the n-th modification (0-based).
    ToggleNth(usize),
    ClearDesign,
    Search,
    /// Open the design frontier.
    Frontier,
    Cancel,
    Apply,
    Undo,
    Redo,
    Write,
    Theme,
    Explain,
    Help,
    Quit,
    SwitchBound,
    AddAtom,
    RemoveAtom,
    FindAtom,
    FoldShared,
    Reload,
    NextPlans,
}

/// One line of the key map.
pub struct Binding {
    pub keys: &'static [(KeyCode, KeyModifiers)],
    /// How the help screen writes the keys.
    pub label: &'static str,
    pub action: Action,
    pub help: &'static str,
}

const NONE: KeyModifiers = KeyModifiers::NONE;
const CTRL: KeyModifiers = KeyModifiers::CONTROL;
const SHIFT: KeyModifiers = KeyModifiers::SHIFT;

macro_rules! nth {
    ($($n:literal => $c:literal),*) => {
        [$(Binding { keys: &[(KeyCode::Char($c), NONE)], label: "", action: Action::ToggleNth($n), help: "" }),*]
    };
}

/// The main screen's keys, in the order the help lists them.
pub const BINDINGS: &[Binding] = &[
    Binding {
        keys: &[(KeyCode::Up, NONE), (KeyCode::Char('k'), NONE)],
        label: "↑ k",
        action: Action::Up,
        help: "move up in the focused pane (the witness pane scrolls)",
    },
    Binding {
        keys: &[(KeyCode::Down, NONE), (KeyCode::Char('j'), NONE)],
        label: "↓ j",
        action: Action::Down,
        help: "move down in the focused pane",
    },
    Binding {
        keys: &[(KeyCode::PageUp, NONE)],
        label: "PgUp",
        action: Action::PageUp,
        help: "move up a page",
    },
    Binding {
        keys: &[(KeyCode::PageDown, NONE)],
        label: "PgDn",
        action: Action::PageDown,
        help: "move down a page",
    },
    Binding {
        keys: &[(KeyCode::Tab, NONE)],
        label: "Tab",
        action: Action::NextPane,
        help: "next pane (modifications, suggestions, initial states, witness)",
    },
    Binding {
        keys: &[(KeyCode::BackTab, SHIFT), (KeyCode::BackTab, NONE)],
        label: "S-Tab",
        action: Action::PrevPane,
        help: "previous pane",
    },
    Binding {
        keys: &[(KeyCode::Char(' '), NONE)],
        label: "Space",
        action: Action::Toggle,
        help: "toggle the selected modification (in suggestions: apply)",
    },
    Binding {
        keys: &[],
        label: "1-9",
        action: Action::ToggleNth(0),
        help: "toggle the n-th modification",
    },
    Binding {
        keys: &[(KeyCode::Char('0'), NONE)],
        label: "0",
        action: Action::ClearDesign,
        help: "clear the design (no modification)",
    },
    Binding {
        keys: &[(KeyCode::Char('s'), NONE)],
        label: "s",
        action: Action::Search,
        help: "search the cheapest designs within the pair's limits",
    },
    Binding {
        keys: &[(KeyCode::Char('f'), NONE)],
        label: "f",
        action: Action::Frontier,
        help: "the design frontier: what each unit of cost buys (Enter applies a point)",
    },
    Binding {
        keys: &[(KeyCode::Esc, NONE)],
        label: "Esc",
        action: Action::Cancel,
        help: "cancel the search; close a popup or the suggestions",
    },
    Binding {
        keys: &[(KeyCode::Enter, NONE)],
        label: "Enter",
        action: Action::Apply,
        help: "apply the selected suggestion (on an atom: new candidate)",
    },
    Binding {
        keys: &[(KeyCode::Char('u'), NONE)],
        label: "u",
        action: Action::Undo,
        help: "undo the last change of the design",
    },
    Binding {
        keys: &[(KeyCode::Char('r'), CTRL), (KeyCode::Char('U'), SHIFT)],
        label: "C-r U",
        action: Action::Redo,
        help: "redo",
    },
    Binding {
        keys: &[
            (KeyCode::Char('b'), NONE),
            (KeyCode::Left, NONE),
            (KeyCode::Right, NONE),
        ],
        label: "b ← →",
        action: Action::SwitchBound,
        help: "show the witness of the other bound (MnGD / MxGD)",
    },
    Binding {
        keys: &[(KeyCode::Char('a'), NONE)],
        label: "a",
        action: Action::AddAtom,
        help: "on an atom: new candidate \"add it\" (then both/robot/human)",
    },
    Binding {
        keys: &[(KeyCode::Char('x'), NONE)],
        label: "x",
        action: Action::RemoveAtom,
        help: "on an atom: new candidate \"remove it\" (then both/robot/human)",
    },
    Binding {
        keys: &[(KeyCode::Char('/'), NONE)],
        label: "/",
        action: Action::FindAtom,
        help: "find any atom of F, to make it a new candidate",
    },
    Binding {
        keys: &[(KeyCode::Char('z'), NONE)],
        label: "z",
        action: Action::FoldShared,
        help: "fold or unfold the atoms both initial states share",
    },
    Binding {
        keys: &[(KeyCode::Char('w'), NONE)],
        label: "w",
        action: Action::Write,
        help: "write the design and new candidates as a manifest",
    },
    Binding {
        keys: &[(KeyCode::Char('R'), SHIFT), (KeyCode::Char('R'), NONE)],
        label: "R",
        action: Action::Reload,
        help: "reload the pair's files now",
    },
    Binding {
        keys: &[(KeyCode::Char('p'), NONE)],
        label: "p",
        action: Action::NextPlans,
        help: "which plans count: all, optimal only, optimum + 1 (SPEC §6)",
    },
    Binding {
        keys: &[(KeyCode::Char('t'), NONE)],
        label: "t",
        action: Action::Theme,
        help: "next theme",
    },
    Binding {
        keys: &[(KeyCode::Char('e'), NONE)],
        label: "e",
        action: Action::Explain,
        help: "explain GSD, MnGD, MxGD and the design problem, with this pair's numbers",
    },
    Binding {
        keys: &[
            (KeyCode::Char('?'), NONE),
            (KeyCode::Char('?'), SHIFT),
            (KeyCode::F(1), NONE),
        ],
        label: "? F1",
        action: Action::Help,
        help: "this help",
    },
    Binding {
        keys: &[(KeyCode::Char('q'), NONE), (KeyCode::Char('c'), CTRL)],
        label: "q C-c",
        action: Action::Quit,
        help: "quit (asks once more while work is not written)",
    },
];

const NTH: [Binding; 9] =
    nth!(0 => '1', 1 => '2', 2 => '3', 3 => '4', 4 => '5', 5 => '6', 6 => '7', 7 => '8', 8 => '9');

/// The action a key asks for on the main screen.
pub fn action_for(key: KeyEvent) -> Option<Action> {
    // Terminals disagree on whether Shift is reported with an upper-case letter.
    let mods = key.modifiers & (KeyModifiers::CONTROL | KeyModifiers::SHIFT | KeyModifiers::ALT);
    BINDINGS
        .iter()
        .chain(NTH.iter())
        .find(|b| b.keys.iter().any(|&(c, m)| c == key.code && m == mods))
        .map(|b| b.action)
}

/// How a mouse or popup hint writes a key.
pub fn label_of(action: Action) -> &'static str {
    BINDINGS
        .iter()
        .find(|b| b.action == action)
        .map_or("", |b| b.label)
}
