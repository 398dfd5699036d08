//! Property test: no request handler panics, whatever the text and the position.
//!
//! Texts are drawn from pieces of the language (brackets, holes, units, keywords,
//! names) and characters that stress position conversion (astral characters, `\r`),
//! so that most of them are half-written programs rather than noise.

use std::str::FromStr;

use lsp_types::Uri;
use proptest::prelude::*;

use super::document::Document;
use super::stdlib_files::StdlibFiles;
use super::{completion, definition, diagnostics, formatting, hover, symbols};
use crate::load::FsResolver;

const PIECES: &[&str] = &[
    "(",
    ")",
    "{",
    "}",
    "?",
    "?d",
    " in ",
    "..",
    "0.5 m",
    "2 deg",
    "1e400",
    "\u{1F697}",
    "é",
    "\r\n",
    "\n",
    "\r",
    "\"",
    "//",
    "///",
    " and ",
    " or ",
    "not ",
    " when ",
    " otherwise",
    "concept ",
    "builtin ",
    "preference ",
    "domain ",
    "objects ",
    "terrains ",
    "learned ",
    "from ",
    "optimal ",
    "->",
    ":",
    ",",
    "=",
    "==",
    "<",
    "is_on",
    "distance_to",
    "car",
    "road",
    "x",
    "-",
    "/",
    " ",
    "import ",
    "\"lib.syn\"",
    "if ",
    " then ",
    " else ",
];

fn text() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(PIECES), 0..80).prop_map(|p| p.concat())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn handlers_never_panic(text in text(), at in 0usize..400) {
        let uri = Uri::from_str("untitled:fuzz").unwrap();
        let mut doc = Document::new(uri.clone(), 1, text.clone());
        doc.check(&FsResolver::default());
        let offset = at.min(text.len());
        let mut stdlib = StdlibFiles::default();
        for compiled in [doc.compiled(), doc.context()].into_iter().flatten() {
            diagnostics::for_document(compiled, &uri, true, &mut stdlib);
            hover::hover(compiled, &text, offset, true);
            definition::definition(compiled, offset);
            if let Some(parsed) = compiled.root_parsed() {
                symbols::symbols(&parsed.module, &text, &uri, at % 2 == 0);
            }
        }
        completion::complete(doc.context(), &text, at, at % 2 == 0);
        formatting::format_document(&text);
    }
}
