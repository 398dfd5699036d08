//! Reading what was typed: one entry of input → one [`Command`].
//!
//! Commands start with `:` (`learn`, `explain` and `at X Y` also work without it).
//! Anything starting with a definition keyword is a definition; anything else is an
//! expression, evaluated at a pixel when it ends in `at X Y`. Parsing never fails: input
//! that fits no command becomes [`Command::Invalid`] with a message saying what would.

/// One thing to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    Help(Option<String>),
    Load(String),
    Scene(String),
    DemosLoad(String),
    DemosSave(String),
    DemosList,
    Demo {
        x: u32,
        y: u32,
        label: String,
        sentence: Option<String>,
    },
    Type(String),
    /// An expression at a pixel, or the preference (`expr` is `None`).
    At {
        expr: Option<String>,
        x: u32,
        y: u32,
    },
    /// An expression typed without a pixel: its type is shown.
    Expr(String),
    Define(String),
    /// `:says "SENTENCE"`: merge an explanation into the sketch.
    Says(String),
    Preference(Option<String>),
    Learn,
    /// `:ask`: propose the most informative pixel of the scene and wait for its label.
    Ask,
    ExplainPixel {
        x: u32,
        y: u32,
    },
    ExplainDemos,
    Show,
    Save(Option<String>),
    Program,
    Quit {
        force: bool,
    },
    Nothing,
    Invalid(String),
}

/// Every command name, for `:help` and completion.
pub const COMMANDS: &[&str] = &[
    ":help", ":load", ":scene", ":demos", ":demo", ":type", ":show", ":save", ":program", ":pref",
    ":learn", ":ask", ":explain", ":quit", ":quit!",
];

pub fn parse(input: &str) -> Command {
    let text = input.trim();
    if text.is_empty() {
        return Command::Nothing;
    }
    if crate::syntax::starts_definition(text) {
        return Command::Define(text.to_string());
    }
    let (head, rest) = match text.find(char::is_whitespace) {
        Some(i) => (&text[..i], text[i..].trim()),
        None => (text, ""),
    };
    match head {
        ":help" | ":h" | ":?" => Command::Help((!rest.is_empty()).then(|| rest.to_string())),
        ":load" | ":l" => needs_arg(rest, ":load PROGRAM", |a| Command::Load(a.to_string())),
        ":scene" => needs_arg(rest, ":scene DIR", |a| Command::Scene(a.to_string())),
        ":demos" => match rest.split_once(char::is_whitespace) {
            _ if rest.is_empty() => Command::DemosList,
            Some(("save", file)) => Command::DemosSave(file.trim().to_string()),
            None if rest == "save" => Command::Invalid("usage: :demos save FILE".into()),
            _ => Command::DemosLoad(rest.to_string()),
        },
        ":demo" => parse_demo(rest),
        ":type" | ":t" => needs_arg(rest, ":type EXPR", |a| Command::Type(a.to_string())),
        ":show" => no_arg(rest, ":show", Command::Show),
        ":save" | ":w" => Command::Save((!rest.is_empty()).then(|| rest.to_string())),
        ":program" | ":p" => no_arg(rest, ":program", Command::Program),
        ":says" => match rest.strip_prefix('"').and_then(|s| s.strip_suffix('"')) {
            Some(sentence) if !sentence.trim().is_empty() => Command::Says(sentence.to_string()),
            _ => Command::Invalid("usage: :says \"SENTENCE\" (in quotes)".into()),
        },
        ":pref" => Command::Preference((!rest.is_empty()).then(|| rest.to_string())),
        ":learn" | "learn" => no_arg(rest, "learn", Command::Learn),
        ":ask" | "ask" => no_arg(rest, ":ask", Command::Ask),
        ":explain" | "explain" => parse_explain(rest),
        ":quit" | ":q" | ":exit" => no_arg(rest, ":quit", Command::Quit { force: false }),
        ":quit!" | ":q!" => no_arg(rest, ":quit!", Command::Quit { force: true }),
        "at" => match pixel(rest) {
            Some((x, y)) => Command::At { expr: None, x, y },
            None => Command::Invalid("usage: at X Y (pixel coordinates, whole numbers)".into()),
        },
        _ if head.starts_with(':') => Command::Invalid(format!(
            "unknown command `{head}`{}; `:help` lists the commands",
            match crate::check::closest(head, COMMANDS.iter().copied()) {
                Some(c) => format!(" (did you mean `{c}`?)"),
                None => String::new(),
            }
        )),
        _ => match split_at_pixel(text) {
            Some((expr, x, y)) => Command::At {
                expr: Some(expr.to_string()),
                x,
                y,
            },
            None => Command::Expr(text.to_string()),
        },
    }
}

fn needs_arg(rest: &str, usage: &str, f: impl FnOnce(&str) -> Command) -> Command {
    if rest.is_empty() {
        Command::Invalid(format!("usage: {usage}"))
    } else {
        f(rest)
    }
}

fn no_arg(rest: &str, name: &str, command: Command) -> Command {
    if rest.is_empty() {
        command
    } else {
        Command::Invalid(format!("`{name}` takes no arguments"))
    }
}

fn pixel(text: &str) -> Option<(u32, u32)> {
    let mut parts = text.split_whitespace();
    let x = parts.next()?.parse().ok()?;
    let y = parts.next()?.parse().ok()?;
    parts.next().is_none().then_some((x, y))
}

/// `EXPR at X Y` → `(EXPR, X, Y)`.
fn split_at_pixel(text: &str) -> Option<(&str, u32, u32)> {
    let words: Vec<&str> = text.rsplitn(4, char::is_whitespace).collect();
    if words.len() < 4 || words[2] != "at" {
        return None;
    }
    let (x, y) = (words[1].parse().ok()?, words[0].parse().ok()?);
    let expr = words[3].trim();
    (!expr.is_empty()).then_some((expr, x, y))
}

fn parse_demo(rest: &str) -> Command {
    const USAGE: &str = "usage: :demo X Y LABEL [\"sentence\"]";
    let mut parts = rest.splitn(4, char::is_whitespace);
    let (Some(x), Some(y), Some(label)) = (parts.next(), parts.next(), parts.next()) else {
        return Command::Invalid(USAGE.into());
    };
    let (Ok(x), Ok(y)) = (x.parse::<u32>(), y.parse::<u32>()) else {
        return Command::Invalid(format!("{USAGE}: X and Y are whole pixel coordinates"));
    };
    let sentence = parts.next().map(str::trim).filter(|s| !s.is_empty());
    let sentence = match sentence {
        None => None,
        Some(s) => match s.strip_prefix('"').and_then(|s| s.strip_suffix('"')) {
            Some(inner) => Some(inner.to_string()),
            None => return Command::Invalid(format!("{USAGE}: put the sentence in quotes")),
        },
    };
    Command::Demo {
        x,
        y,
        label: label.to_string(),
        sentence,
    }
}

fn parse_explain(rest: &str) -> Command {
    if rest == "demos" {
        return Command::ExplainDemos;
    }
    match pixel(rest) {
        Some((x, y)) => Command::ExplainPixel { x, y },
        None => Command::Invalid("usage: explain X Y, or explain demos".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_commands() {
        assert_eq!(parse(":load a.syn"), Command::Load("a.syn".into()));
        assert_eq!(parse("  "), Command::Nothing);
        assert_eq!(parse(":quit!"), Command::Quit { force: true });
        assert_eq!(
            parse(":says \"safe since it is on a sidewalk\""),
            Command::Says("safe since it is on a sidewalk".into())
        );
        assert!(matches!(parse(":says unquoted"), Command::Invalid(_)));
        assert_eq!(parse("learn"), Command::Learn);
        assert_eq!(parse("explain demos"), Command::ExplainDemos);
        assert_eq!(parse("explain 3 4"), Command::ExplainPixel { x: 3, y: 4 });
        assert_eq!(
            parse(":demos save d.toml"),
            Command::DemosSave("d.toml".into())
        );
        assert_eq!(parse(":demos d.toml"), Command::DemosLoad("d.toml".into()));
        assert_eq!(
            parse(":demo 10 20 good \"by the door\""),
            Command::Demo {
                x: 10,
                y: 20,
                label: "good".into(),
                sentence: Some("by the door".into())
            }
        );
    }

    #[test]
    fn reads_pixels_and_expressions() {
        assert_eq!(
            parse("distance_to(car) > 2 at 5 6"),
            Command::At {
                expr: Some("distance_to(car) > 2".into()),
                x: 5,
                y: 6
            }
        );
        assert_eq!(
            parse("at 1 2"),
            Command::At {
                expr: None,
                x: 1,
                y: 2
            }
        );
        assert_eq!(parse("is_on(tiles)"), Command::Expr("is_on(tiles)".into()));
        assert!(matches!(parse("concept c = true"), Command::Define(_)));
    }

    #[test]
    fn bad_input_says_what_would_work() {
        let Command::Invalid(m) = parse(":laod x") else {
            panic!()
        };
        assert!(m.contains(":load"), "{m}");
        assert!(matches!(parse(":demo 1 x good"), Command::Invalid(_)));
        assert!(matches!(
            parse(":demo 1 2 good unquoted"),
            Command::Invalid(_)
        ));
        assert!(matches!(parse("at -1 2"), Command::Invalid(_)));
        assert!(matches!(parse(":show now"), Command::Invalid(_)));
        assert!(matches!(parse(":type"), Command::Invalid(_)));
    }
}
