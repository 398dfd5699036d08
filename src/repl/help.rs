//! `:help`: one entry per command, and the overview that lists them.

/// `(name, usage, what it does)` for every command, in the order `:help` lists them.
pub const ENTRIES: &[(&str, &str, &str)] = &[
    (":load", ":load PROGRAM", "Load a .syn program (replacing the session's program)."),
    (":scene", ":scene DIR", "Use the scene in DIR (a directory with scene.toml) for pixels, demonstrations and :show. Ctrl-C while it loads keeps the previous scene."),
    (":demos", ":demos [FILE | save FILE]", "Load demonstrations from FILE, list them (no argument), or save them as a demonstrations file."),
    (":demo", ":demo X Y LABEL [\"sentence\"]", "Add a demonstration: pixel (X, Y) of the current scene should be LABEL."),
    (":type", ":type EXPR", "Show the type of an expression (bool, meters, degrees, …)."),
    ("at", "[EXPR] at X Y", "Evaluate EXPR (or, without one, the preference) at pixel (X, Y) of the current scene."),
    ("define", "concept … | preference … | domain … | learned …", "Typing a definition adds it, or replaces the one with the same name; the program is checked again."),
    (":says", ":says \"SENTENCE\"", "Merge an explanation (\"safe since it is on a sidewalk\") into the sketch: new conditions and holes to learn."),
    (":pref", ":pref [NAME]", "Choose which preference `at`, learn, explain and :show use (without NAME: show the choice)."),
    (":learn", "learn", "Learn the holes from the demonstrations (MaxSMT). Ctrl-C stops the solver and keeps the previous program."),
    (":ask", ":ask", "Propose the pixel of the current scene whose label the demonstrations leave most uncertain, marked on the preview; answer with its label (or `skip`), and the program is learned again and the change reported."),
    (":explain", "explain X Y | explain demos", "Say why pixel (X, Y) gets its label, or how the program does on each demonstration."),
    (":show", ":show", "Label the current scene: write the overlay PNG, print its path and a small coloured preview."),
    (":program", ":program", "Print the session's program text."),
    (":save", ":save [FILE]", "Write the program to FILE (or the file it was loaded from), atomically."),
    (":quit", ":quit | :quit!", "Leave. With unsaved changes :quit warns; :quit! leaves anyway."),
    (":help", ":help [COMMAND]", "This overview, or the help of one command."),
];

/// The overview (`topic` `None`) or one command's help.
pub fn help(topic: Option<&str>) -> Result<String, String> {
    match topic {
        None => {
            // Long usages (the definition forms) get their description on the next line.
            const WIDTH: usize = 30;
            let mut out = String::from("Commands (`:help COMMAND` for one):\n");
            for (_, usage, what) in ENTRIES {
                let first = what.split(". ").next().unwrap_or(what);
                let first = first.trim_end_matches('.');
                if usage.chars().count() > WIDTH {
                    out.push_str(&format!("  {usage}\n  {:WIDTH$}  {first}\n", ""));
                } else {
                    out.push_str(&format!("  {usage:WIDTH$}  {first}\n"));
                }
            }
            out.push_str("Input continues on the next line while a bracket or a rule is open; two empty lines end it.\n");
            out.push_str("Ctrl-C stops a command that takes long and leaves the session as it was; at the prompt it clears the line.\n");
            Ok(out)
        }
        Some(topic) => {
            let wanted = topic.trim();
            let bare = wanted.trim_end_matches('!');
            let key = if bare.starts_with(':') || bare == "at" || bare == "define" {
                bare.to_string()
            } else {
                format!(":{bare}")
            };
            ENTRIES
                .iter()
                .find(|e| e.0 == key)
                .map(|(_, usage, what)| format!("{usage}\n  {what}\n"))
                .ok_or_else(|| format!("no command `{wanted}`; `:help` lists them"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_command_has_help() {
        for name in crate::repl::command::COMMANDS {
            assert!(help(Some(name)).is_ok(), "no help for {name}");
        }
        for topic in ["learn", "at", "define", "quit!"] {
            assert!(help(Some(topic)).is_ok(), "no help for {topic}");
        }
        assert!(help(Some(":nope")).is_err());
        assert!(help(None).unwrap().contains(":demo X Y LABEL"));
    }
}
