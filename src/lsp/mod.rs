//! The language server, `synapse lsp`: LSP over stdio, for any editor.
//!
//! Takes the editor's unsaved texts and produces what the editor shows: diagnostics
//! (the same codes, messages and severities as `synapse check`), hovers, definitions,
//! completions, an outline and canonical formatting. Every answer comes from the same
//! front end as the command line: [`crate::load::compile`] on the in-memory text, with
//! imports resolved relative to the document through [`FsResolver`] (overlaid with the
//! unsaved text of other open documents, [`overlay`]).
//!
//! Invariants: positions cross the protocol as UTF-16 columns and are converted in one
//! place ([`position`]); nothing in a handler panics on user text, and a handler that
//! panics anyway answers with an error instead of ending the session ([`server`]); input
//! that is not a message (bad framing, bad JSON, a body over 64 MiB) is answered with a
//! JSON-RPC error and skipped, never ending the session either ([`framing`], [`wire`]).
//!
//! One idea per module: [`document`] (text and its check), [`lookup`] (what is under
//! the cursor), [`diagnostics`], [`hover`], [`definition`], [`completion`],
//! [`symbols`], [`formatting`]; [`locations`] and [`stdlib_files`] turn spans into
//! places an editor can open, including the embedded prelude.

pub mod client;
pub mod completion;
pub mod definition;
pub mod describe;
pub mod diagnostics;
pub mod document;
pub mod formatting;
pub mod framing;
pub mod hover;
pub mod locations;
pub mod lookup;
pub mod overlay;
pub mod position;
pub mod repair;
#[cfg(test)]
mod robustness_tests;
pub mod server;
pub mod stdlib_files;
pub mod symbols;
pub mod uri;
pub mod wire;

use crate::load::FsResolver;
pub use server::Ended;

/// Serves one session on stdin/stdout until the client says `exit` or goes away.
pub fn run_stdio(resolver: FsResolver) -> Result<Ended, String> {
    let (stdin, stdout) = (std::io::stdin(), std::io::stdout());
    server::serve(wire::Wire::new(stdin.lock(), stdout.lock()), resolver)
}
