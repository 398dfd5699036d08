//! `synapse repl`: load, edit, learn, explain and look at a program interactively.
//!
//! The core is [`Session`]: it takes the text of one entry and returns [`Output`]s, with
//! no terminal in sight, so tests drive it directly. [`terminal`] is the thin rustyline
//! front end (history, multi-line input, completion, highlighting, Ctrl-C). Pieces:
//! [`command`] reads an entry, [`complete`] completes words, [`input`] decides when an entry is complete, [`probe`]
//! types and evaluates typed expressions, [`pixel`] evaluates one pixel, [`program_text`]
//! splices definitions into the program text, [`says`] merges a sentence into the sketch,
//! [`job`] runs long commands on a worker thread so that Ctrl-C stops them at once and
//! leaves the session as it was.

mod ask;
pub mod command;
pub mod complete;
pub mod demo_file;
pub mod help;
pub mod highlight;
pub mod input;
pub mod job;
pub mod output;
pub mod pixel;
pub mod probe;
pub mod program_text;
pub mod says;
pub mod session;
pub mod terminal;

pub use output::{Output, Reported};
pub use session::{Session, SessionOptions};
