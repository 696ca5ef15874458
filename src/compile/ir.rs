//! A parameterless STRIPS task with conditional effects and action costs, and its PDDL text.
//!
//! The builders in [`super::build`] fill this in; [`Task::domain_text`] and
//! [`Task::problem_text`] write it. The output is plain PDDL that Fast Downward and our own
//! parser accept: every fluent is a ground atom over domain constants, every action has
//! `:parameters ()`, every action states its cost, comments are ASCII-safe single lines.

use std::fmt::Write;

/// A literal: an atom, by its index in [`Task::atoms`], and its sign. Numbers, not names, so
/// that building a task and grounding it ([`super::direct`]) hash and copy no strings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Lit {
    pub atom: u32,
    pub pos: bool,
}

impl Lit {
    pub fn pos(atom: u32) -> Lit {
        Lit { atom, pos: true }
    }
    pub fn neg(atom: u32) -> Lit {
        Lit { atom, pos: false }
    }
    fn write(&self, atoms: &[String], out: &mut String) {
        let name = &atoms[self.atom as usize];
        if self.pos {
            out.push_str(name);
        } else {
            let _ = write!(out, "(not {name})");
        }
    }
}

/// A conditional effect: when every literal of `cond` holds, apply `eff`.
#[derive(Clone, Debug)]
pub struct When {
    pub cond: Vec<Lit>,
    pub eff: Vec<Lit>,
}

#[derive(Clone, Debug)]
pub struct Action {
    pub name: String,
    /// One comment line: what the action stands for.
    pub note: String,
    pub pre: Vec<Lit>,
    pub eff: Vec<Lit>,
    pub when: Vec<When>,
    pub cost: u64,
}

/// Actions of one kind under one comment.
#[derive(Clone, Debug)]
pub struct Block {
    pub title: String,
    pub actions: Vec<Action>,
}

/// Lines (declarations, init atoms or goal literals) under one comment.
#[derive(Clone, Debug)]
pub struct Group<T> {
    pub title: String,
    pub items: Vec<T>,
}

#[derive(Clone, Debug, Default)]
pub struct Task {
    /// Comment lines at the top of both files.
    pub header: Vec<String>,
    pub domain_name: String,
    pub problem_name: String,
    pub constants: Vec<String>,
    pub predicates: Vec<Group<String>>,
    /// Every atom a literal or the initial state names, as written (`(r-on a b)`).
    pub atoms: Vec<String>,
    pub blocks: Vec<Block>,
    pub init: Vec<Group<u32>>,
    pub goal: Vec<Group<Lit>>,
}

/// Text safe inside a `;` comment: one line, printable.
pub fn comment(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

fn conj(out: &mut String, atoms: &[String], lits: &[Lit]) {
    out.push_str("(and");
    for l in lits {
        out.push(' ');
        l.write(atoms, out);
    }
    out.push(')');
}

impl Task {
    fn write_header(&self, out: &mut String) {
        for h in &self.header {
            let _ = writeln!(out, ";; {}", comment(h));
        }
    }

    pub fn domain_text(&self) -> String {
        let mut out = String::new();
        self.write_header(&mut out);
        let _ = writeln!(out, "(define (domain {})", self.domain_name);
        out.push_str(
            "  (:requirements :strips :negative-preconditions :conditional-effects :action-costs)\n",
        );
        if !self.constants.is_empty() {
            out.push_str(
                "  ;; The objects of both models. Fast Downward accepts objects in action bodies\n  ;; only as domain constants.\n  (:constants",
            );
            for (i, c) in self.constants.iter().enumerate() {
                out.push_str(if i % 8 == 0 { "\n    " } else { " " });
                out.push_str(c);
            }
            out.push_str(")\n");
        }
        out.push_str("  (:predicates\n");
        for g in &self.predicates {
            let _ = writeln!(out, "    ;; {}", comment(&g.title));
            for d in &g.items {
                let _ = writeln!(out, "    {d}");
            }
        }
        out.push_str("  )\n  (:functions (total-cost) - number)\n");
        for b in &self.blocks {
            let _ = writeln!(out, "\n  ;; {}", comment(&b.title));
            if b.actions.is_empty() {
                out.push_str("  ;; (none)\n");
            }
            for a in &b.actions {
                let _ = writeln!(out, "  ; {}", comment(&a.note));
                let _ = writeln!(out, "  (:action {}", a.name);
                out.push_str("    :parameters ()\n    :precondition ");
                conj(&mut out, &self.atoms, &a.pre);
                out.push_str("\n    :effect (and");
                for l in &a.eff {
                    out.push(' ');
                    l.write(&self.atoms, &mut out);
                }
                for w in &a.when {
                    out.push_str("\n      (when ");
                    conj(&mut out, &self.atoms, &w.cond);
                    out.push(' ');
                    conj(&mut out, &self.atoms, &w.eff);
                    out.push(')');
                }
                let _ = writeln!(out, "\n      (increase (total-cost) {})))", a.cost);
            }
        }
        out.push_str(")\n");
        out
    }

    pub fn problem_text(&self) -> String {
        let mut out = String::new();
        self.write_header(&mut out);
        let _ = writeln!(out, "(define (problem {})", self.problem_name);
        let _ = writeln!(out, "  (:domain {})", self.domain_name);
        out.push_str("  (:init\n");
        for g in &self.init {
            let _ = writeln!(out, "    ;; {}", comment(&g.title));
            for &a in &g.items {
                let _ = writeln!(out, "    {}", self.atoms[a as usize]);
            }
        }
        out.push_str("    (= (total-cost) 0))\n  (:goal (and\n");
        for g in &self.goal {
            let _ = writeln!(out, "    ;; {}", comment(&g.title));
            for l in &g.items {
                out.push_str("    ");
                l.write(&self.atoms, &mut out);
                out.push('\n');
            }
        }
        out.push_str("  ))\n  (:metric minimize (total-cost)))\n");
        out
    }
}

/// A PDDL identifier from free text: lower case, letters, digits, `-` and `_`; other runs
/// become one `-`.
pub fn ident(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars().flat_map(char::to_lowercase) {
        if c.is_ascii_alphanumeric() || c == '_' {
            out.push(c);
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    let t = out.trim_matches('-');
    if t.is_empty() {
        "x".to_string()
    } else {
        t.to_string()
    }
}
