//! From sentences to sketches: the paper's SketchSynth and concept-library update.
//!
//! Takes a program (a sketch, possibly empty), a parsed explanation ([`crate::nl::Parse`])
//! and the user's concept library; produces new `.syn` text that checks and is
//! formatted. One idea per file: `vocab` (a checked program → the parser's vocabulary),
//! `atoms` (literals compared up to holes and complementary concepts), `naming` (hole
//! names for new literals), `update` (the merge rules), `library` (concept files: read,
//! define, learn from demonstrations, store), `entities` (a missing class is not a missing
//! predicate).

mod atoms;
mod entities;
mod library;
mod naming;
mod update;
mod vocab;

pub use atoms::{Algebra, Atom};
pub use entities::missing_entity;
pub use library::{
    check_definition, definition_from_file, learn_concept, library_dir, load_library, parse_define,
    store, suggested_name, Definition, CONCEPT_LABELS,
};
pub use naming::HoleNamer;
pub use update::{update_sketch, Change, SketchRequest, SketchUpdate};
pub use vocab::{labels_of, program_signatures, vocabulary, SigParam, Signature};
