//! The terminal front end of the REPL: a rustyline editor around a [`Session`].
//!
//! It adds only what needs a terminal: persistent history, multi-line input (rustyline's
//! `Validator` asks [`super::input::is_complete`]), completion of commands, names, classes and
//! holes, highlighting, and Ctrl-C. In the editor Ctrl-C abandons the entry being typed;
//! while a command runs (also the ones the command line starts with) it sets the flag the
//! session polls, so a long command stops and leaves the session as it was. Ctrl-D is
//! `:quit`.

use std::borrow::Cow;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use rustyline::completion::{Completer, FilenameCompleter, Pair};
use rustyline::error::ReadlineError;
use rustyline::highlight::{CmdKind, Highlighter};
use rustyline::hint::Hinter;
use rustyline::history::FileHistory;
use rustyline::validate::{ValidationContext, ValidationResult, Validator};
use rustyline::{Config, Context, Editor, Helper};

use crate::repl::complete::{complete, wants_file};
use crate::repl::highlight::highlight;
use crate::repl::input::is_complete;
use crate::repl::{Output, Session, SessionOptions};

/// Set by the SIGINT handler while a command runs; cleared before each command.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Longer lines are shown as typed: highlighting runs on every keystroke.
const HIGHLIGHT_LIMIT: usize = 4096;

/// What `synapse repl` was started with.
#[derive(Debug, Clone, Default)]
pub struct StartOptions {
    pub program: Option<PathBuf>,
    pub scene: Option<PathBuf>,
    pub demos: Option<PathBuf>,
    pub session: SessionOptions,
}

struct ReplHelper {
    words: Vec<String>,
    files: FilenameCompleter,
    color: bool,
}

impl Completer for ReplHelper {
    type Candidate = Pair;

    fn complete(
        &self,
        line: &str,
        pos: usize,
        ctx: &Context<'_>,
    ) -> rustyline::Result<(usize, Vec<Pair>)> {
        let before = line.get(..pos).unwrap_or(line);
        if wants_file(before) {
            return self.files.complete(line, pos, ctx);
        }
        let (start, found) = complete(&self.words, before);
        let candidates = found
            .into_iter()
            .map(|(display, replacement)| Pair {
                display,
                replacement,
            })
            .collect();
        Ok((start, candidates))
    }
}

impl Hinter for ReplHelper {
    type Hint = String;
}

impl Highlighter for ReplHelper {
    fn highlight<'l>(&self, line: &'l str, _pos: usize) -> Cow<'l, str> {
        if self.color && line.len() <= HIGHLIGHT_LIMIT {
            Cow::Owned(highlight(line))
        } else {
            Cow::Borrowed(line)
        }
    }

    fn highlight_char(&self, _line: &str, _pos: usize, kind: CmdKind) -> bool {
        self.color && kind != CmdKind::MoveCursor
    }
}

impl Validator for ReplHelper {
    fn validate(&self, ctx: &mut ValidationContext) -> rustyline::Result<ValidationResult> {
        Ok(if is_complete(ctx.input()) {
            ValidationResult::Valid(None)
        } else {
            ValidationResult::Incomplete
        })
    }
}

impl Helper for ReplHelper {}

/// `$XDG_STATE_HOME/synapse/history`, else `~/.synapse_history`.
pub fn history_path() -> Option<PathBuf> {
    if let Some(state) = std::env::var_os("XDG_STATE_HOME").filter(|s| !s.is_empty()) {
        let dir = PathBuf::from(state).join("synapse");
        let _ = std::fs::create_dir_all(&dir);
        return Some(dir.join("history"));
    }
    std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".synapse_history"))
}

#[cfg(unix)]
extern "C" fn on_sigint(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// While the editor reads a line the terminal is in raw mode and Ctrl-C arrives as a key;
/// the rest of the time it is SIGINT, which must set the flag instead of ending the REPL.
fn install_sigint_handler() {
    #[cfg(unix)]
    {
        let handler: extern "C" fn(libc::c_int) = on_sigint;
        // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
        unsafe {
            libc::signal(libc::SIGINT, handler as libc::sighandler_t);
        }
    }
}

fn print(outputs: &[Output], color: bool) {
    let mut stdout = std::io::stdout().lock();
    for o in outputs {
        let _ = stdout.write_all(o.render(color).as_bytes());
    }
    let _ = stdout.flush();
}

/// Runs the commands and returns when one of them quits.
fn run_line(session: &mut Session, line: &str, color: bool) -> bool {
    INTERRUPTED.store(false, Ordering::SeqCst);
    // A bug of ours must not end the session and lose the user's work.
    let outputs = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        session.execute(line, &INTERRUPTED)
    }))
    .unwrap_or_else(|_| {
        vec![Output::Error(
            "internal error while running this command (a bug); the session goes on".into(),
        )]
    });
    if INTERRUPTED.load(Ordering::SeqCst) {
        // The terminal echoed `^C` where the cursor was; answer on a line of its own.
        println!();
    }
    print(&outputs, color);
    outputs.iter().any(|o| matches!(o, Output::Quit))
}

/// The REPL; returns the process exit code.
pub fn run(start: StartOptions) -> i32 {
    let color = std::io::stdout().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let mut session = Session::new(start.session.clone());
    // Before the first command: Ctrl-C during `--scene BIG` interrupts the load, not the REPL.
    install_sigint_handler();
    for (command, arg) in [
        (":load", &start.program),
        (":scene", &start.scene),
        (":demos", &start.demos),
    ] {
        if let Some(path) = arg {
            run_line(
                &mut session,
                &format!("{command} {}", path.display()),
                color,
            );
        }
    }
    let config = Config::builder()
        .auto_add_history(false)
        .history_ignore_dups(true)
        .and_then(|b| b.max_history_size(10_000))
        .map(|b| b.build())
        .unwrap_or_default();
    let mut editor: Editor<ReplHelper, FileHistory> = match Editor::with_config(config) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: cannot start the line editor: {e}");
            return 2;
        }
    };
    editor.set_helper(Some(ReplHelper {
        words: session.completion_words(),
        files: FilenameCompleter::new(),
        color,
    }));
    let history = history_path();
    if let Some(path) = &history {
        let _ = editor.load_history(path);
    }
    println!("synapse repl — `:help` lists the commands, `:quit` leaves");
    // Bytes that are not UTF-8 make the editor drop the line with an error; only a
    // terminal that keeps failing ends the session.
    let mut failures = 0;
    loop {
        // While `:ask` waits for a label the prompt says so.
        let prompt = if session.is_asking() {
            "answer> "
        } else {
            "synapse> "
        };
        let line = match editor.readline(prompt) {
            Ok(line) => {
                failures = 0;
                line
            }
            Err(ReadlineError::Interrupted) => continue,
            Err(ReadlineError::Eof) => ":quit".to_string(),
            Err(e) => {
                failures += 1;
                eprintln!("error: cannot read this input ({e}); it is ignored");
                if failures >= 50 {
                    eprintln!("error: the terminal keeps failing; leaving");
                    return 2;
                }
                continue;
            }
        };
        if !line.trim().is_empty() {
            let _ = editor.add_history_entry(line.as_str());
            if let Some(path) = &history {
                let _ = editor.save_history(path);
            }
        }
        if run_line(&mut session, &line, color) {
            return 0;
        }
        if let Some(helper) = editor.helper_mut() {
            helper.words = session.completion_words();
        }
    }
}
