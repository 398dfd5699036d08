//! Drives a program in a detached tmux session on a private socket: type into it, read
//! its screen. Used by the REPL's terminal tests.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

pub struct Tmux {
    socket: PathBuf,
    /// Prompt lines in the history when the last line was typed: the next prompt to
    /// wait for is a later one.
    prompts: usize,
    /// How much of the captured history earlier expectations consumed.
    seen: usize,
}

pub fn available() -> bool {
    Command::new("tmux")
        .arg("-V")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

impl Tmux {
    /// Starts `command` (a shell command line) in a 200×50 pane.
    pub fn start(dir: &Path, command: &str) -> Tmux {
        // A fresh socket per session: a server that is still shutting down must not meet
        // the next one.
        static STARTED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = STARTED.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        let socket = dir.join(format!("tmux-{n}.sock"));
        let conf = dir.join("tmux.conf");
        std::fs::write(&conf, "set -g history-limit 100000\nset -g status off\n").unwrap();
        let status = Command::new("tmux")
            .arg("-S")
            .arg(&socket)
            .arg("-f")
            .arg(&conf)
            .args(["new-session", "-d", "-x", "200", "-y", "50", "-s", "repl"])
            .arg(command)
            .status()
            .unwrap();
        assert!(status.success(), "tmux new-session failed");
        Tmux {
            socket,
            seen: 0,
            prompts: 0,
        }
    }

    fn tmux(&self, args: &[&str]) -> std::process::Output {
        Command::new("tmux")
            .arg("-S")
            .arg(&self.socket)
            .args(args)
            .output()
            .unwrap()
    }

    /// Types `text` literally.
    pub fn type_text(&self, text: &str) {
        // In pieces: tmux limits the length of one command.
        let mut rest = text;
        while !rest.is_empty() {
            let mut cut = rest.len().min(1000);
            while !rest.is_char_boundary(cut) {
                cut -= 1;
            }
            let (piece, tail) = rest.split_at(cut);
            let out = self.tmux(&["send-keys", "-t", "repl", "-l", "--", piece]);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            rest = tail;
        }
    }

    /// Sends raw bytes (any byte but NUL).
    pub fn type_bytes(&self, bytes: &[u8]) {
        let mut args = vec![
            "send-keys".to_string(),
            "-t".into(),
            "repl".into(),
            "-H".into(),
        ];
        args.extend(bytes.iter().map(|b| format!("{b:02x}")));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = self.tmux(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }

    /// Sends named keys (`Enter`, `C-c`, `Tab`).
    pub fn keys(&self, keys: &[&str]) {
        let mut args = vec!["send-keys", "-t", "repl"];
        args.extend_from_slice(keys);
        let out = self.tmux(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }

    /// The whole pane history, wrapped lines joined.
    pub fn screen(&self) -> String {
        let out = self.tmux(&["capture-pane", "-p", "-J", "-S", "-", "-t", "repl"]);
        if !out.status.success() {
            return format!(
                "(tmux capture-pane failed: {})",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    fn prompt_count(&self) -> usize {
        self.screen().lines().filter(|l| is_prompt(l)).count()
    }

    /// Waits until the REPL shows a prompt it did not show when the last line was typed,
    /// and nothing is typed after it. Keys typed while a command runs, or while the line
    /// editor restarts, can be swallowed, so tests type at fresh prompts only.
    pub fn wait_prompt(&self, timeout: Duration) {
        let started = Instant::now();
        loop {
            let out = self.tmux(&["capture-pane", "-p", "-t", "repl"]);
            let screen = String::from_utf8_lossy(&out.stdout).into_owned();
            let last = screen
                .lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("");
            let bare = matches!(last.trim_end(), "synapse>" | "answer>");
            if bare && self.prompt_count() > self.prompts {
                return;
            }
            if started.elapsed() > timeout {
                let history = self.screen();
                let tail: Vec<&str> = history.lines().rev().take(40).collect();
                let tail: Vec<&str> = tail
                    .into_iter()
                    .rev()
                    .map(|l| l.get(..300).unwrap_or(l))
                    .collect();
                panic!(
                    "no new empty prompt within {timeout:?}; the screen shows:\n{screen}\nthe history ends:\n{}",
                    tail.join("\n")
                );
            }
            std::thread::sleep(Duration::from_millis(30));
        }
    }

    /// Types `line` at the next fresh prompt and presses Enter.
    pub fn enter(&mut self, line: &str, timeout: Duration) {
        self.wait_prompt(timeout);
        self.prompts = self.prompt_count();
        self.type_text(line);
        self.keys(&["Enter"]);
    }

    /// Ctrl-C, then waits for the prompt it brings.
    pub fn interrupt(&mut self, timeout: Duration) {
        self.prompts = self.prompt_count();
        self.keys(&["C-c"]);
        self.wait_prompt(timeout);
        self.prompts = self.prompt_count() - 1;
    }

    /// Marks the current prompt as seen (after typing without [`Tmux::enter`]).
    pub fn typed(&mut self) {
        self.prompts = self.prompt_count();
    }

    /// Waits until `text` appears after everything earlier expectations matched.
    pub fn expect(&mut self, text: &str, timeout: Duration) {
        let started = Instant::now();
        loop {
            let screen = self.screen();
            let rest = screen.get(self.seen..).unwrap_or("");
            if let Some(i) = rest.find(text) {
                self.seen += i + text.len();
                return;
            }
            if started.elapsed() > timeout {
                panic!(
                    "the screen did not show {text:?} within {timeout:?}; after the last match it shows:\n{rest}"
                );
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// The process id of the program the pane runs (the shell's child), on Linux.
    pub fn program_pid(&self) -> Option<u32> {
        let out = self.tmux(&["display-message", "-p", "-t", "repl", "#{pane_pid}"]);
        let shell = String::from_utf8_lossy(&out.stdout).trim().to_string();
        let children =
            std::fs::read_to_string(format!("/proc/{shell}/task/{shell}/children")).ok()?;
        children.split_whitespace().next()?.parse().ok()
    }

    /// Whether `text` appears (anywhere after the last match) within `timeout`.
    pub fn shows(&mut self, text: &str, timeout: Duration) -> bool {
        let started = Instant::now();
        while started.elapsed() < timeout {
            let screen = self.screen();
            if let Some(i) = screen.get(self.seen..).unwrap_or("").find(text) {
                self.seen += i + text.len();
                return true;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        false
    }
}

/// The REPL's prompts: `synapse>`, and `answer>` while `:ask` waits for a label.
fn is_prompt(line: &str) -> bool {
    line.starts_with("synapse>") || line.starts_with("answer>")
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.tmux(&["kill-server"]);
    }
}

/// The CPU time (user and system, in seconds) process `pid` has used so far, on Linux.
pub fn cpu_seconds(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the command name (which may hold spaces), from the third on.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks: u64 = fields.get(11)?.parse::<u64>().ok()? + fields.get(12)?.parse::<u64>().ok()?;
    // SAFETY: sysconf has no preconditions.
    let per_second = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
    (per_second > 0).then(|| ticks as f64 / per_second as f64)
}

/// A shell command line that runs the REPL in `root` with a private history and output
/// directory (and `args` after its own), then prints its exit status and stays open so the
/// status can be read.
pub fn repl_command(root: &Path, state: &Path, extra_env: &str, args: &str) -> String {
    let bin = env!("CARGO_BIN_EXE_synapse");
    format!(
        "cd '{}' && env -u NO_COLOR TERM=xterm-256color XDG_STATE_HOME='{}' {extra_env} '{bin}' repl --out-dir '{}' {args}; echo \"EXIT=$?\"; sleep 600",
        root.display(),
        state.display(),
        state.join("out").display()
    )
}
