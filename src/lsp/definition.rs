//! Go to definition: where the thing under the cursor is defined.
//!
//! Concepts and builtins go to their name in the defining file (the materialised
//! prelude for the standard library), holes to their first use, classes to their entry
//! in a `domain` block, labels to the preference's label set and parameters to the
//! parameter list. Plain expressions have no definition.

use super::lookup::{self, Target};
use crate::load::Compiled;
use crate::source::FileId;
use crate::syntax::ast::{Ident, Item, Span};

/// The file and span that define what is at `offset`.
pub fn definition(compiled: &Compiled, offset: usize) -> Option<(FileId, Span)> {
    let found = lookup::at(compiled, offset)?;
    let program = &compiled.checked.program;
    match found.target {
        Target::Concept(id) => {
            let origin = &program.concepts.get(id)?.origin;
            Some(name_of_item(compiled, origin.file, &origin.span))
        }
        Target::Builtin(id) => {
            let origin = &program.builtins.get(id)?.origin;
            Some(name_of_item(compiled, origin.file, &origin.span))
        }
        Target::Preference(index) => {
            let origin = &program.preferences.get(index)?.origin;
            Some(name_of_item(compiled, origin.file, &origin.span))
        }
        Target::Hole(id) => program.holes.get(id)?.uses.first().cloned(),
        Target::Class(name, _) => class_entry(compiled, &name),
        Target::Label { preference, label } => {
            let origin = &program.preferences.get(preference)?.origin;
            let name = program.preferences.get(preference)?.labels.get(label)?;
            items_of(compiled, origin.file).find_map(|item| match item {
                Item::Preference(p) if p.span == origin.span => p
                    .labels
                    .iter()
                    .find(|l| l.name == *name)
                    .map(|l| (origin.file, l.span.clone())),
                _ => None,
            })
        }
        Target::Param { name, of, .. } => {
            compiled
                .root_parsed()?
                .module
                .items
                .iter()
                .find_map(|item| {
                    let params = match item {
                        Item::Concept(c) if c.name.name == of => &c.params,
                        Item::Builtin(b) if b.name.name == of => &b.params,
                        _ => return None,
                    };
                    params
                        .iter()
                        .find(|p| p.name.name == name)
                        .map(|p| (compiled.root(), p.name.span.clone()))
                })
        }
        Target::Expr(_) => None,
    }
}

fn items_of(compiled: &Compiled, file: FileId) -> impl Iterator<Item = &Item> {
    compiled
        .modules
        .iter()
        .filter(move |(f, _)| *f == file)
        .flat_map(|(_, parsed)| parsed.module.items.iter())
}

/// The name of the definition whose item span is `span`, or the whole item when the
/// AST has no such item (which would be a mismatch between checker and parser).
fn name_of_item(compiled: &Compiled, file: FileId, span: &Span) -> (FileId, Span) {
    let name: Option<&Ident> = items_of(compiled, file).find_map(|item| match item {
        Item::Concept(c) if c.span == *span => Some(&c.name),
        Item::Builtin(b) if b.span == *span => Some(&b.name),
        Item::Preference(p) if p.span == *span => Some(&p.name),
        _ => None,
    });
    (file, name.map_or_else(|| span.clone(), |n| n.span.clone()))
}

/// The first `domain` entry declaring `class`, in load order (the one the checker keeps).
fn class_entry(compiled: &Compiled, class: &str) -> Option<(FileId, Span)> {
    compiled.modules.iter().find_map(|(file, parsed)| {
        parsed.module.items.iter().find_map(|item| {
            let Item::Domain(d) = item else { return None };
            d.sections
                .iter()
                .flat_map(|s| s.classes.iter())
                .find(|c| c.name == class)
                .map(|c| (*file, c.span.clone()))
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::compile_str;

    fn defined_text(text: &str, at: &str, delta: usize) -> Option<(bool, String)> {
        let compiled = compile_str("t.syn", text);
        let offset = text.find(at).unwrap() + delta;
        let (file, span) = definition(&compiled, offset)?;
        let source = compiled.sources.text(file);
        Some((file == compiled.root(), source[span].to_string()))
    }

    #[test]
    fn goes_to_names_in_this_file_and_in_the_prelude() {
        let text = "domain { objects car }\n\
            concept near(d: meters) -> bool = distance_to(car) < d\n\
            preference p -> {a, b} {\n    a when near(?d) and is_on(road) and ?d > 1\n    b otherwise\n}\n";
        assert_eq!(
            defined_text(text, "near(?d", 1),
            Some((true, "near".into()))
        );
        assert_eq!(defined_text(text, "car) <", 0), Some((true, "car".into())));
        assert_eq!(defined_text(text, "d\npref", 0), Some((true, "d".into())));
        // The hole's first use, from its second.
        let first = defined_text(text, "?d > 1", 0);
        assert_eq!(first, Some((true, "?d".into())));
        assert_eq!(
            defined_text(text, "is_on", 0),
            Some((false, "is_on".into()))
        );
        assert_eq!(
            defined_text(text, "distance_to", 3),
            Some((false, "distance_to".into()))
        );
        assert_eq!(
            defined_text(text, "b otherwise", 0),
            Some((true, "b".into()))
        );
        assert_eq!(defined_text(text, "1\n", 0), None);
    }
}
