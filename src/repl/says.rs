//! `:says "SENTENCE"`: a person's explanation merged into the session's sketch, through
//! the same parser and sketch update as `synapse sketch --says`.
//!
//! Takes the session's compiled program and the sentence; produces the new program text
//! (formatted, checked) and a one-line description of the change. Phrases that look like
//! predicates the program lacks are refused with the list, so the user can define them
//! as concepts first.

use crate::diagnostics::{codes, Diagnostic};
use crate::learn::pick_preference;
use crate::load::Compiled;
use crate::nl::parser_from_env;
use crate::repl::probe::SessionModule;
use crate::sketch::{labels_of, load_library, update_sketch, vocabulary, SketchRequest};

/// The update `sentence` makes, as new program text and what changed.
pub struct Said {
    pub text: String,
    pub change: String,
    /// Words the parser could not place (the update ignores them).
    pub unknown: Vec<String>,
}

pub fn says(
    compiled: &Compiled,
    module: &SessionModule,
    preference: Option<&str>,
    sentence: &str,
    library_dir: &std::path::Path,
) -> Result<Said, Diagnostic> {
    let program = &compiled.checked.program;
    let pref = pick_preference(program, preference).map_err(|d| {
        if program.preferences.is_empty() {
            d.with_hint("define the preference first, e.g. `preference is_safe -> {safe, unsafe} { unsafe otherwise }`")
        } else {
            d
        }
    })?;
    let labels = labels_of(program, pref);
    let parser = parser_from_env().map_err(Diagnostic::from)?;
    let library = load_library(library_dir)?;
    let vocab = vocabulary(program, &library, &labels);
    let parse = parser
        .parse(sentence, &vocab, None)
        .map_err(Diagnostic::from)?;
    if !parse.unknown_predicates.is_empty() {
        return Err(Diagnostic::error(
            codes::UNKNOWN_NAME,
            format!(
                "the sentence needs predicates the program does not have: {}",
                parse.unknown_predicates.join(", ")
            ),
        )
        .with_hint("define each as a concept (`concept NAME = …`), then say the sentence again"));
    }
    // The update splices rules into the text, which it expects in the canonical layout
    // (a one-line `{ unsafe otherwise }` block does not survive it); its result is
    // formatted anyway, so formatting first changes nothing else.
    let formatted = compiled
        .root_parsed()
        .and_then(|p| crate::format::format(p, compiled.sources.text(compiled.root())))
        .map(|text| {
            SessionModule {
                text,
                ..module.clone()
            }
            .compile()
        })
        .filter(|c| !c.has_errors());
    let compiled = formatted.as_ref().unwrap_or(compiled);
    let name = program.preferences[pref].name.clone();
    let request = SketchRequest {
        parse: &parse,
        preference: Some(&name),
        new_preference: None,
    };
    let recompile = |text: &str| {
        SessionModule {
            text: text.to_string(),
            ..module.clone()
        }
        .compile()
    };
    let update = update_sketch(compiled, &library, &request, &recompile)?;
    Ok(Said {
        text: update.text,
        change: update.change.to_string(),
        unknown: parse.unknown,
    })
}
