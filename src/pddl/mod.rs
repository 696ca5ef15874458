//! The PDDL front end: a reader and parser of our own with a byte span on every node.

pub mod ast;
mod check;
pub mod parse;
pub mod sexp;

pub use ast::*;
pub use parse::{SUPPORTED_REQUIREMENTS, parse_domain, parse_problem};
