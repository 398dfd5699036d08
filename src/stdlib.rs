//! The standard library, written in the language and embedded in the binary.

/// `(name, text)` of every standard library module; `import NAME` finds them.
pub const MODULES: &[(&str, &str)] = &[
    ("prelude", include_str!("../stdlib/prelude.syn")),
    ("parking", include_str!("../stdlib/parking.syn")),
];

pub const PRELUDE: &str = "prelude";

pub fn module(name: &str) -> Option<&'static str> {
    MODULES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

/// The name diagnostics show for a standard library file.
pub fn display_name(name: &str) -> String {
    format!("<stdlib>/{name}.syn")
}
