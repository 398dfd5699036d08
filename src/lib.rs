//! synapse: a toolchain for a small neuro-symbolic preference language.
//!
//! The stages, in pipeline order, each in its own module:
//! `source` (texts) → `syntax` (logos lexer, lalrpop parser, AST with spans) →
//! `check` (name resolution, type and unit checking) → `holes` (numbering and typing of
//! holes) → `ir` (inlined, pixel-vectorised DAG) → `eval` over `scene` feature fields /
//! partial evaluation into `solve` (MaxSMT) → `explain`.

pub mod cancel;
pub mod check;
pub mod cli;
pub mod demos;
pub mod diagnostics;
pub mod eval;
pub mod explain;
pub mod format;
pub mod fsutil;
pub mod holes;
pub mod ir;
pub mod learn;
pub mod lifelong;
pub mod load;
pub mod lsp;
pub mod memory;
pub mod nl;
pub mod partial;
pub mod perceive;
pub mod printable;
pub mod render;
pub mod repl;
pub mod scene;
pub mod scene_dirs;
pub mod scenegen;
pub mod sketch;
pub mod solve;
pub mod source;
pub mod stdlib;
pub mod syntax;
pub mod synthetic;
pub mod writeback;
