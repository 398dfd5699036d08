//! The REPL's core: a session holds a program (as text, re-checked after every change),
//! the current scene and the demonstrations typed or loaded so far, and runs commands on
//! them. It knows nothing of terminals: [`Session::execute`] takes the text of one entry
//! and returns [`Output`]s; a cancellation flag is the only thing it reads from outside.
//!
//! Every command that reads the program, a scene, demonstrations or the solver runs its
//! work as a [`job`]: when the flag is set (Ctrl-C) it answers at once with an
//! [`Output::Interrupted`] saying what was not done, and the session is as it was before
//! the command, because state changes only from a finished job's result.
//!
//! Invariants: `compiled` is always the compilation of `text`; a definition that would
//! break a program that checked is refused (the program stays as it was); `dirty` is set
//! by every change of `text` since the last load or save.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

use crate::cancel::Cancel;
use crate::check::types::Type;
use crate::demos::{self, Demo, DemoKind};
use crate::diagnostics::{codes, Diagnostic};
use crate::eval::{evaluate_cancellable, hole_values, Cancellable};
use crate::explain;
use crate::fsutil::{read_text, write_atomic, ReadText};
use crate::ir::lower;
use crate::learn::{learn, pick_preference, LearnOptions, LearnResult};
use crate::load::Compiled;
use crate::render::{overlay, png_bytes};
use crate::repl::command::{self, Command};
use crate::repl::help;
use crate::repl::job;
use crate::repl::output::{Output, Reported};
use crate::repl::pixel::{label_at, node_values};
use crate::repl::probe::{self, SessionModule};
use crate::repl::program_text::{self, Change};
use crate::repl::says;
use crate::scene::Scene;
use crate::scene_dirs::SceneDirs;
use crate::sketch::library_dir;
use crate::solve::Limits;
use crate::source::SourceMap;
use crate::syntax::ast::Item;
use crate::syntax::parse_file;
use crate::writeback::{number, write_back};

/// Settings fixed when a session starts.
#[derive(Debug, Clone)]
pub struct SessionOptions {
    /// Extra directories for `import NAME` (as `--lib`).
    pub library_dirs: Vec<PathBuf>,
    /// Where `:show` writes overlays.
    pub out_dir: PathBuf,
    /// The solver's time limit for `learn`.
    pub time_limit: Duration,
}

impl Default for SessionOptions {
    fn default() -> Self {
        SessionOptions {
            library_dirs: Vec::new(),
            out_dir: std::env::temp_dir().join(format!("synapse-repl-{}", std::process::id())),
            time_limit: Duration::from_secs(30),
        }
    }
}

pub struct Session {
    pub(super) options: SessionOptions,
    text: String,
    /// The file the program was loaded from (and `:save` writes by default).
    path: Option<PathBuf>,
    pub(super) compiled: Compiled,
    dirty: bool,
    scene_dir: Option<PathBuf>,
    scene: Option<Arc<Scene>>,
    pub(super) scenes: SceneDirs,
    pub(super) demos: Vec<Demo>,
    preference: Option<String>,
    shows: usize,
    /// `:quit` was refused because of unsaved changes; a second one leaves.
    quit_warned: bool,
    /// The question `:ask` is waiting for an answer to.
    pub(super) asked: Option<super::ask::Question>,
    /// Pixels the person chose not to answer (`skip`): never asked again.
    pub(super) skipped: Vec<(PathBuf, u32, u32)>,
}

impl Session {
    pub fn new(options: SessionOptions) -> Self {
        let module = SessionModule {
            name: "<session>".into(),
            text: String::new(),
            dir: None,
            library_dirs: options.library_dirs.clone(),
        };
        let compiled = module.compile();
        let scenes = SceneDirs::new(&compiled.checked.program);
        Session {
            options,
            text: String::new(),
            path: None,
            compiled,
            dirty: false,
            scene_dir: None,
            scene: None,
            scenes,
            demos: Vec::new(),
            preference: None,
            shows: 0,
            quit_warned: false,
            asked: None,
            skipped: Vec::new(),
        }
    }

    pub fn text(&self) -> &str {
        &self.text
    }

    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    pub fn demos(&self) -> &[Demo] {
        &self.demos
    }

    pub fn compiled(&self) -> &Compiled {
        &self.compiled
    }

    /// Runs one entry of input. Never panics on any input; `cancel` (set from another
    /// thread or a signal handler) stops a long command and leaves the session unchanged.
    pub fn execute(&mut self, input: &str, cancel: &AtomicBool) -> Vec<Output> {
        let mut before = Vec::new();
        if self.asked.is_some() {
            match self.answer(input, cancel) {
                super::ask::Answer::Taken(out) => return out,
                super::ask::Answer::Dropped(note) => before.push(note),
            }
        }
        let mut out = self.run_command(input, cancel);
        before.append(&mut out);
        before
    }

    /// Whether `:ask` is waiting for the label of a pixel (the front end shows another
    /// prompt then).
    pub fn is_asking(&self) -> bool {
        self.asked.is_some()
    }

    fn run_command(&mut self, input: &str, cancel: &AtomicBool) -> Vec<Output> {
        let parsed = command::parse(input);
        if !matches!(parsed, Command::Quit { .. } | Command::Nothing) {
            self.quit_warned = false;
        }
        let result = match parsed {
            Command::Nothing => Ok(vec![]),
            Command::Invalid(m) => Ok(vec![Output::Error(m)]),
            Command::Help(topic) => Ok(vec![match help::help(topic.as_deref()) {
                Ok(t) => Output::Text(t),
                Err(m) => Output::Error(m),
            }]),
            Command::Load(path) => self.load(Path::new(&path), cancel),
            Command::Scene(dir) => self.set_scene(Path::new(&dir), cancel),
            Command::DemosLoad(file) => self.load_demos(Path::new(&file), cancel),
            Command::DemosSave(file) => self.save_demos(Path::new(&file)),
            Command::DemosList => Ok(vec![Output::Text(self.list_demos())]),
            Command::Demo {
                x,
                y,
                label,
                sentence,
            } => self.add_demo(x, y, &label, sentence),
            Command::Type(expr) | Command::Expr(expr) => self.type_of(&expr, cancel),
            Command::At { expr, x, y } => self.at(expr.as_deref(), x, y, cancel),
            Command::Define(text) => self.define(&text, cancel),
            Command::Says(sentence) => self.says(&sentence, cancel),
            Command::Preference(name) => self.choose_preference(name),
            Command::Learn => self.learn(cancel),
            Command::Ask => self.ask(cancel),
            Command::ExplainPixel { x, y } => self.explain_pixel(x, y, cancel),
            Command::ExplainDemos => self.explain_demos(cancel),
            Command::Show => self.show(cancel),
            Command::Save(file) => self.save(file.as_deref().map(Path::new)),
            Command::Program => Ok(vec![Output::Text(if self.text.is_empty() {
                "(the program is empty)".into()
            } else {
                self.text.clone()
            })]),
            Command::Quit { force } => Ok(vec![self.quit(force)]),
        };
        result.unwrap_or_else(|r| vec![Output::Diagnostics(r)])
    }

    // ------------------------------------------------------------------ program

    fn module(&self) -> SessionModule {
        self.module_of(self.path.as_deref(), self.text.clone())
    }

    /// `text` as the session's program, read from `path`.
    fn module_of(&self, path: Option<&Path>, text: String) -> SessionModule {
        SessionModule {
            name: path
                .map(|p| p.display().to_string())
                .unwrap_or_else(|| "<session>".into()),
            text,
            dir: path.and_then(|p| p.parent()).map(Path::to_path_buf),
            library_dirs: self.library_dirs(),
        }
    }

    /// `--lib` directories with the concept library first (as `synapse sketch` uses
    /// them), so imports a `:says` update adds resolve.
    fn library_dirs(&self) -> Vec<PathBuf> {
        let concepts = library_dir(&self.options.library_dirs);
        let mut dirs = vec![concepts.clone()];
        dirs.extend(
            self.options
                .library_dirs
                .iter()
                .filter(|d| **d != concepts)
                .cloned(),
        );
        dirs
    }

    /// Compiles `text` (read from `path`) as the new program, as a job; when its domain
    /// differs, the scene is loaded again for it. Nothing changes until [`Session::commit`];
    /// `None` when interrupted.
    fn revise(&self, text: String, path: Option<PathBuf>, cancel: &AtomicBool) -> Option<Revision> {
        let module = self.module_of(path.as_deref(), text);
        let old_domain = self.compiled.checked.program.domain.clone();
        let scene_dir = self.scene_dir.clone();
        job::run(cancel, move |stop| {
            let compiled = module.compile();
            let new_domain = (compiled.checked.program.domain != old_domain).then(|| {
                let scenes = SceneDirs::new(&compiled.checked.program);
                let scene = scene_dir.map(|dir| scenes.load_cancellable(&dir, stop));
                NewDomain { scenes, scene }
            });
            Revision {
                text: module.text,
                path,
                compiled,
                new_domain,
            }
        })
    }

    /// Makes a revised program the session's.
    fn commit(&mut self, revision: Revision) -> Vec<Output> {
        self.text = revision.text;
        self.path = revision.path;
        self.compiled = revision.compiled;
        let mut out = Vec::new();
        if let Some(NewDomain { scenes, scene }) = revision.new_domain {
            self.scenes = scenes;
            match scene {
                Some(Ok(s)) => self.scene = Some(s),
                Some(Err(d)) => {
                    self.scene = None;
                    out.push(Output::Diagnostics(d.into()));
                }
                None => {}
            }
        }
        out
    }

    pub(super) fn reported(&self, diagnostics: Vec<Diagnostic>) -> Reported {
        Reported::new(self.compiled.sources.clone(), diagnostics)
    }

    fn load(&mut self, path: &Path, cancel: &AtomicBool) -> Result<Vec<Output>, Reported> {
        let text = match read_text(path) {
            Ok(ReadText::Text(t)) => t,
            Ok(ReadText::NotUtf8 { valid_up_to }) => {
                return Err(Diagnostic::error(
                    codes::INVALID_UTF8,
                    format!(
                        "{} is not UTF-8 text: the bytes after offset {valid_up_to} are not valid UTF-8",
                        path.display()
                    ),
                )
                .with_hint("save the file as UTF-8")
                .into())
            }
            Err(e) => {
                return Err(Diagnostic::error(
                    codes::SCENE_IO,
                    format!("cannot read {}: {e}", path.display()),
                )
                .into())
            }
        };
        let Some(revision) = self.revise(text, Some(path.to_path_buf()), cancel) else {
            return Ok(interrupted(format!(
                "{} was not loaded; the program is unchanged",
                path.display()
            )));
        };
        self.preference = None;
        let mut out = self.commit(revision);
        self.dirty = false;
        let program = &self.compiled.checked.program;
        let concepts = program
            .concepts
            .iter()
            .filter(|c| c.origin.file == program.root)
            .count();
        let mut message = format!(
            "loaded {}: {} concept{}, {} preference{}, {} hole{}",
            path.display(),
            concepts,
            if concepts == 1 { "" } else { "s" },
            program.preferences.len(),
            if program.preferences.len() == 1 {
                ""
            } else {
                "s"
            },
            program.holes.len(),
            if program.holes.len() == 1 { "" } else { "s" },
        );
        let unfilled = program.holes.unfilled().count();
        if unfilled > 0 {
            message.push_str(&format!(" ({unfilled} not learned yet)"));
        }
        if !self.compiled.diagnostics.is_empty() {
            out.insert(
                0,
                Output::Diagnostics(self.reported(self.compiled.diagnostics.clone())),
            );
        }
        out.insert(0, Output::Text(message));
        Ok(out)
    }

    fn define(&mut self, input: &str, cancel: &AtomicBool) -> Result<Vec<Output>, Reported> {
        let mut sources = SourceMap::new();
        let file = sources.add("<input>", input.to_string());
        let parsed = parse_file(file, input);
        if !parsed.diagnostics.is_empty() {
            return Err(Reported::new(sources, parsed.diagnostics));
        }
        let items: Vec<&Item> = parsed
            .module
            .items
            .iter()
            .filter(|i| !matches!(i, Item::Error(_)))
            .collect();
        let mut text = self.text.clone();
        let mut messages = Vec::new();
        for item in &items {
            let Some(key) = program_text::key(item) else {
                continue;
            };
            // One definition keeps its `///` docs: take all that was typed.
            let definition = if items.len() == 1 {
                input
            } else {
                let span = item.span();
                input.get(span).unwrap_or("")
            };
            let (new_text, change) = program_text::splice(&text, definition, &key);
            text = new_text;
            messages.push(format!(
                "{} {}",
                match change {
                    Change::Replaced => "redefined",
                    Change::Added => "defined",
                },
                program_text::describe(item)
            ));
        }
        let had_errors = self.compiled.has_errors();
        let Some(candidate) = self.revise(text, self.path.clone(), cancel) else {
            return Ok(interrupted("nothing was defined; the program is unchanged"));
        };
        if candidate.compiled.has_errors() && !had_errors {
            let diagnostics = candidate.compiled.diagnostics.clone();
            return Err(Reported::new(candidate.compiled.sources, diagnostics));
        }
        let before: Vec<(codes::Code, String)> = self
            .compiled
            .diagnostics
            .iter()
            .map(|d| (d.code, d.message.clone()))
            .collect();
        let mut out = self.commit(candidate);
        self.dirty = true;
        // Only what the definition changed: warnings the program already had were shown
        // when it was loaded.
        let new: Vec<Diagnostic> = self
            .compiled
            .diagnostics
            .iter()
            .filter(|d| !before.contains(&(d.code, d.message.clone())))
            .cloned()
            .collect();
        if !new.is_empty() {
            out.insert(0, Output::Diagnostics(self.reported(new)));
        }
        out.insert(0, Output::Text(messages.join("\n")));
        Ok(out)
    }

    fn says(&mut self, sentence: &str, cancel: &AtomicBool) -> Result<Vec<Output>, Reported> {
        self.checked_program()?;
        let library = library_dir(&self.options.library_dirs);
        let module = self.module();
        let preference = self.preference.clone();
        let sentence = sentence.to_string();
        // The parser may ask a language model over the network: a job like any long step.
        // It compiles the program again, the same as `self.compiled`, which it cannot share.
        let said = job::run(cancel, move |_| {
            let compiled = module.compile();
            says::says(
                &compiled,
                &module,
                preference.as_deref(),
                &sentence,
                &library,
            )
        });
        let unchanged = "the sentence was not merged; the program is unchanged";
        let Some(said) = said else {
            return Ok(interrupted(unchanged));
        };
        let said = said.map_err(|d| self.reported(vec![d]))?;
        let Some(revision) = self.revise(said.text, self.path.clone(), cancel) else {
            return Ok(interrupted(unchanged));
        };
        let mut out = vec![Output::Text(said.change)];
        if !said.unknown.is_empty() {
            out.push(Output::Text(format!(
                "words not understood: {}",
                said.unknown.join(", ")
            )));
        }
        out.extend(self.commit(revision));
        self.dirty = true;
        Ok(out)
    }

    fn checked_program(&self) -> Result<(), Reported> {
        if self.compiled.has_errors() {
            let errors = self
                .compiled
                .diagnostics
                .iter()
                .filter(|d| d.is_error())
                .cloned()
                .collect();
            return Err(self.reported(errors));
        }
        Ok(())
    }

    pub(super) fn pref(&self) -> Result<usize, Reported> {
        self.checked_program()?;
        pick_preference(&self.compiled.checked.program, self.preference.as_deref()).map_err(|d| {
            let d = if self.compiled.checked.program.preferences.len() > 1 {
                Diagnostic::error(d.code, "the program defines several preferences")
                    .with_hint("choose one with `:pref NAME`")
            } else {
                d
            };
            Reported::bare(d)
        })
    }

    fn choose_preference(&mut self, name: Option<String>) -> Result<Vec<Output>, Reported> {
        let program = &self.compiled.checked.program;
        let Some(name) = name else {
            let names: Vec<&str> = program
                .preferences
                .iter()
                .map(|p| p.name.as_str())
                .collect();
            return Ok(vec![Output::Text(match (&self.preference, names.len()) {
                (Some(p), _) => format!("using preference `{p}` (of {})", names.join(", ")),
                (None, 0) => "the program has no preference yet".into(),
                (None, 1) => format!("using preference `{}`, the only one", names[0]),
                (None, _) => format!("none chosen yet; the preferences are {}", names.join(", ")),
            })]);
        };
        pick_preference(program, Some(&name)).map_err(Reported::bare)?;
        self.preference = Some(name.clone());
        Ok(vec![Output::Text(format!("using preference `{name}`"))])
    }

    fn save(&mut self, file: Option<&Path>) -> Result<Vec<Output>, Reported> {
        let Some(path) = file.map(Path::to_path_buf).or_else(|| self.path.clone()) else {
            return Ok(vec![Output::Error(
                "the program has no file yet: `:save FILE`".into(),
            )]);
        };
        let written = write_atomic(&path, self.text.as_bytes()).map_err(|e| {
            Reported::bare(Diagnostic::error(
                codes::SCENE_IO,
                format!("cannot write {}: {e}", path.display()),
            ))
        })?;
        let moved = self.path.as_deref() != Some(path.as_path());
        self.path = Some(path.clone());
        self.dirty = false;
        if moved {
            // Diagnostics should name the file the program now lives in.
            self.compiled = self.module().compile();
        }
        let mut out = vec![Output::Text(format!("saved {}", path.display()))];
        out.extend(written.note(&path).map(Output::Text));
        Ok(out)
    }

    fn quit(&mut self, force: bool) -> Output {
        if self.dirty && !force && !self.quit_warned {
            self.quit_warned = true;
            return Output::Error(
                "the program has unsaved changes: `:save` them, or `:quit!` (or `:quit` again) to leave without saving".into(),
            );
        }
        Output::Quit
    }

    // ------------------------------------------------------------------ scene and pixels

    fn set_scene(&mut self, dir: &Path, cancel: &AtomicBool) -> Result<Vec<Output>, Reported> {
        if !dir.is_dir() {
            return Err(Diagnostic::error(
                codes::SCENE_IO,
                format!("cannot read scene {}: no such directory", dir.display()),
            )
            .into());
        }
        let scenes = self.scenes.clone();
        let path = dir.to_path_buf();
        let Some(loaded) = job::run(cancel, move |stop| scenes.load_cancellable(&path, stop))
        else {
            return Ok(interrupted(format!(
                "the scene was not loaded; {}",
                self.current_scene()
            )));
        };
        self.scene_dir = Some(dir.to_path_buf());
        self.scene = None;
        let scene = loaded.map_err(|d| {
            Reported::bare(d.with_note(
                "the scene is kept as the current one and loaded again when the domain changes",
            ))
        })?;
        self.scene = Some(scene.clone());
        Ok(vec![Output::Text(format!(
            "scene {}: {}×{} pixels",
            dir.display(),
            scene.width(),
            scene.height()
        ))])
    }

    /// Which scene is current, for a message that says what remains.
    fn current_scene(&self) -> String {
        match (&self.scene_dir, &self.scene) {
            (Some(dir), Some(_)) => format!("{} is still the current scene", dir.display()),
            (Some(dir), None) => format!(
                "{} (which did not load) is still the current scene",
                dir.display()
            ),
            _ => "there is still no scene".into(),
        }
    }

    pub(super) fn scene(&self) -> Result<(PathBuf, Arc<Scene>), Reported> {
        match (&self.scene_dir, &self.scene) {
            (Some(dir), Some(scene)) => Ok((dir.clone(), scene.clone())),
            (Some(dir), None) => Err(Diagnostic::error(
                codes::SCENE_INVALID,
                format!("the scene {} did not load", dir.display()),
            )
            .with_hint("fix the program's domain, or choose another scene with `:scene DIR`")
            .into()),
            _ => Err(Diagnostic::error(codes::SCENE_IO, "no scene yet")
                .with_hint("choose one with `:scene DIR`, e.g. `:scene examples/scenes/campus`")
                .into()),
        }
    }

    /// A lone named hole of the program: its type is the one the program gave it (as a
    /// concept body of its own it would have no context to take a unit from).
    fn program_hole(&self, expr: &str) -> Option<&crate::holes::Hole> {
        let name = expr.trim();
        let valid = name.len() > 1
            && name.starts_with('?')
            && name[1..]
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !valid || self.compiled.has_errors() {
            return None;
        }
        self.compiled.checked.program.holes.by_name(&name[1..])
    }

    fn type_of(&self, expr: &str, cancel: &AtomicBool) -> Result<Vec<Output>, Reported> {
        if let Some(hole) = self.program_hole(expr) {
            return Ok(vec![Output::Text(format!("{} : {}", expr.trim(), hole.ty))]);
        }
        let module = self.module();
        let typed = expr.to_string();
        // Checking the expression compiles the whole program it imports.
        let Some(ty) = job::run(cancel, move |_| probe::type_of(&module, &typed)) else {
            return Ok(interrupted("the expression was not checked"));
        };
        let ty: Type = ty?;
        Ok(vec![Output::Text(format!("{expr} : {ty}"))])
    }

    fn at(
        &self,
        expr: Option<&str>,
        x: u32,
        y: u32,
        cancel: &AtomicBool,
    ) -> Result<Vec<Output>, Reported> {
        let not_computed = "the value was not computed";
        let (_, scene) = self.scene()?;
        if let Some(hole) = expr.and_then(|e| self.program_hole(e)) {
            return Ok(vec![Output::Text(match &hole.learned {
                Some(l) => format!(
                    "{} : {}",
                    probe::format_value(l.value as f32, hole.ty, &scene),
                    hole.ty
                ),
                None => format!("{} has no value yet: `learn` it", hole.display()),
            })]);
        }
        if let Some(expr) = expr {
            let module = self.module();
            let typed = expr.to_string();
            let Some(value) = job::run(cancel, move |stop| {
                probe::value_at(&module, &typed, &scene, x, y, stop)
            }) else {
                return Ok(interrupted(not_computed));
            };
            return Ok(vec![Output::Text(value?)]);
        }
        let pref = self.pref()?;
        let program = &self.compiled.checked.program;
        let fail = |d: Diagnostic| self.reported(vec![d]);
        let lowered = lower(program, pref).map_err(fail)?;
        let holes = hole_values(&program.holes, &lowered, &[]).map_err(fail)?;
        // The fields are computed for the whole scene, which is what takes long.
        let ir = lowered.clone();
        let Some(values) = job::run(cancel, move |stop| {
            let fields = Cancellable::new(scene, stop.clone());
            node_values(&ir, &fields, &holes, x, y)
        }) else {
            return Ok(interrupted(not_computed));
        };
        let values = values.map_err(fail)?;
        let text = match label_at(&lowered, &values) {
            Some((rule, label)) => format!(
                "{} (rule {} of `{}`)",
                lowered.labels.get(label).map(String::as_str).unwrap_or("?"),
                rule + 1,
                lowered.name
            ),
            None => format!("no rule of `{}` labels this pixel", lowered.name),
        };
        Ok(vec![Output::Text(text)])
    }

    fn show(&mut self, cancel: &AtomicBool) -> Result<Vec<Output>, Reported> {
        let (dir, scene) = self.scene()?;
        let pref = self.pref()?;
        let program = &self.compiled.checked.program;
        let fail = |d: Diagnostic| self.reported(vec![d]);
        let lowered = lower(program, pref).map_err(fail)?;
        let holes = hole_values(&program.holes, &lowered, &[]).map_err(fail)?;
        let ir = lowered.clone();
        let Some(shown) = job::run(cancel, move |stop| {
            let map = evaluate_cancellable(&ir, scene.as_ref(), &holes, stop)?;
            let png = preview_png(&overlay(scene.image(), &map, 0.45), stop)?;
            Ok::<_, Diagnostic>((map, png))
        }) else {
            return Ok(interrupted("no overlay was made"));
        };
        let (map, png) = shown.map_err(fail)?;
        let path = self.write_preview("overlay", &png)?;
        let shares: Vec<String> = map
            .shares()
            .iter()
            .map(|(l, s)| format!("{l} {:.1}%", 100.0 * s))
            .collect();
        Ok(vec![Output::Preview {
            mark: None,
            path,
            summary: format!(
                "`{}` on {}: {}",
                lowered.name,
                dir.display(),
                shares.join(", ")
            ),
            map,
        }])
    }

    /// Writes a preview image ([`preview_png`]) as `NAME-N.png` in the output directory
    /// (N counts previews).
    pub(super) fn write_preview(&mut self, name: &str, png: &[u8]) -> Result<PathBuf, Reported> {
        let io = |what: String| Reported::bare(Diagnostic::error(codes::SCENE_IO, what));
        std::fs::create_dir_all(&self.options.out_dir).map_err(|e| {
            io(format!(
                "cannot create {}: {e}",
                self.options.out_dir.display()
            ))
        })?;
        self.shows += 1;
        let path = self
            .options
            .out_dir
            .join(format!("{name}-{}.png", self.shows));
        // Previews are the session's own files: no other names to keep in step with.
        let _ = write_atomic(&path, png)
            .map_err(|e| io(format!("cannot write {}: {e}", path.display())))?;
        Ok(path)
    }

    // ------------------------------------------------------------------ demonstrations

    pub(super) fn labels(&self) -> Result<Vec<String>, Reported> {
        let pref = self.pref()?;
        Ok(self.compiled.checked.program.preferences[pref]
            .labels
            .clone())
    }

    fn load_demos(&mut self, file: &Path, cancel: &AtomicBool) -> Result<Vec<Output>, Reported> {
        let labels = self.labels()?;
        let domain = self.compiled.checked.program.domain.clone();
        let path = file.to_path_buf();
        let Some(loaded) = job::run(cancel, move |_| {
            demos::load_for(&path, &labels, Some(&domain))
        }) else {
            return Ok(interrupted(format!(
                "no demonstrations were added ({} as before)",
                self.demos.len()
            )));
        };
        let loaded = loaded.map_err(Reported::bare)?;
        let n = loaded.len();
        self.demos.extend(loaded);
        Ok(vec![Output::Text(format!(
            "{n} demonstrations from {} ({} in all)",
            file.display(),
            self.demos.len()
        ))])
    }

    fn add_demo(
        &mut self,
        x: u32,
        y: u32,
        label: &str,
        sentence: Option<String>,
    ) -> Result<Vec<Output>, Reported> {
        let labels = self.labels()?;
        if !labels.iter().any(|l| l == label) {
            return Err(Diagnostic::error(
                codes::LABEL_NOT_IN_SET,
                format!("`{label}` is not a label of the preference"),
            )
            .with_note(format!("its labels are {}", labels.join(", ")))
            .into());
        }
        let (dir, scene) = self.scene()?;
        if x >= scene.width() || y >= scene.height() {
            return Err(Diagnostic::error(
                codes::DEMOS_INVALID,
                format!(
                    "pixel ({x}, {y}) is outside the scene, which is {}×{}",
                    scene.width(),
                    scene.height()
                ),
            )
            .into());
        }
        let id = format!("repl-{}", self.demos.len() + 1);
        self.demos.push(Demo {
            id: id.clone(),
            sentence,
            weight: 1.0,
            kind: DemoKind::Pixels {
                scene: dir,
                pixels: vec![(x, y, label.to_string())],
                mask: None,
            },
        });
        Ok(vec![Output::Text(format!(
            "demonstration {id}: ({x}, {y}) is {label} ({} in all)",
            self.demos.len()
        ))])
    }

    fn list_demos(&self) -> String {
        if self.demos.is_empty() {
            return "no demonstrations yet: `:demo X Y LABEL` or `:demos FILE`".into();
        }
        let mut out = String::new();
        for d in &self.demos {
            let what = match &d.kind {
                DemoKind::Features { label, .. } => format!("{label}, a feature vector"),
                DemoKind::Pixels { scene, pixels, .. } => match pixels.as_slice() {
                    [(x, y, l)] => format!("{l} at ({x}, {y}) of {}", scene.display()),
                    _ => format!(
                        "{} pixels ({}) of {}",
                        pixels.len(),
                        d.label().unwrap_or("mixed labels"),
                        scene.display()
                    ),
                },
            };
            out.push_str(&format!("  {}: {what}", d.id));
            if let Some(s) = &d.sentence {
                out.push_str(&format!(" \"{s}\""));
            }
            out.push('\n');
        }
        out
    }

    fn save_demos(&self, file: &Path) -> Result<Vec<Output>, Reported> {
        let text = super::demo_file::to_toml(&self.demos).map_err(Reported::bare)?;
        let written = write_atomic(file, text.as_bytes()).map_err(|e| {
            Reported::bare(Diagnostic::error(
                codes::DEMOS_INVALID,
                format!("cannot write {}: {e}", file.display()),
            ))
        })?;
        let mut out = vec![Output::Text(format!(
            "saved {} demonstrations to {}",
            self.demos.len(),
            file.display()
        ))];
        out.extend(written.note(file).map(Output::Text));
        Ok(out)
    }

    // ------------------------------------------------------------------ learning

    fn learn(&mut self, cancel: &AtomicBool) -> Result<Vec<Output>, Reported> {
        let Some(result) = self.run_learning(cancel)? else {
            return Ok(interrupted(
                "nothing was learned; the program keeps its previous values",
            ));
        };
        let mut out = vec![Output::Text(learn_summary(&result))];
        out.extend(self.learn_warnings(&result));
        out.extend(self.adopt(&result, cancel)?);
        Ok(out)
    }

    /// Learns the preference from the session's demonstrations (a job: `None` when
    /// interrupted, and the solver stops too). The program is not changed; see
    /// [`Session::adopt`].
    pub(super) fn run_learning(
        &self,
        cancel: &AtomicBool,
    ) -> Result<Option<LearnResult>, Reported> {
        let pref = self.pref()?;
        if self.demos.is_empty() {
            return Err(Diagnostic::error(
                codes::DEMOS_INVALID,
                "there are no demonstrations to learn from",
            )
            .with_hint("add some with `:demo X Y LABEL` or `:demos FILE`")
            .into());
        }
        let limits = Limits {
            time: self.options.time_limit,
            ..Limits::default()
        };
        let program = self.compiled.checked.program.clone();
        let demos = self.demos.clone();
        let scenes = self.scenes.clone();
        let learned = job::run(cancel, move |stop| {
            let options = LearnOptions {
                limits,
                cancel: stop.clone(),
                ..LearnOptions::default()
            };
            learn(&program, pref, &demos, &scenes, &options)
        });
        match learned {
            None => Ok(None),
            Some(r) => r.map(Some).map_err(|d| self.reported(vec![d])),
        }
    }

    /// Learning's warnings (conflicting demonstrations, values at a bound, …), if any.
    pub(super) fn learn_warnings(&self, result: &LearnResult) -> Option<Output> {
        let warnings = crate::learn::warnings(result, self.options.time_limit.as_secs_f64());
        (!warnings.is_empty())
            .then(|| Output::Diagnostics(Reported::new(self.compiled.sources.clone(), warnings)))
    }

    /// Writes learned values into the session's program.
    pub(super) fn adopt(
        &mut self,
        result: &LearnResult,
        cancel: &AtomicBool,
    ) -> Result<Vec<Output>, Reported> {
        let values = result.new_values();
        let summary = format!(
            "Learned in the REPL from {} demonstrations ({} satisfied).{}",
            result.demos.len(),
            result.satisfied_demos(),
            result.limit_note()
        );
        let text = write_back(&self.compiled, &values, "repl", &summary)
            .map_err(|d| self.reported(vec![d]))?;
        // The session's text is assembled from what was typed, not laid out by a person:
        // it is kept in the formatter's layout (a file's own layout is kept by `learn`).
        let text = crate::format::format(&parse_file(0, &text), &text).unwrap_or(text);
        let Some(revision) = self.revise(text, self.path.clone(), cancel) else {
            return Ok(interrupted(
                "the learned values were not written into the program, which keeps its previous values",
            ));
        };
        let out = self.commit(revision);
        self.dirty = true;
        Ok(out)
    }

    // ------------------------------------------------------------------ explanations

    /// The hole values the program runs with: learned ones, `None` for the others.
    fn learned_values(&self) -> Vec<Option<f64>> {
        self.compiled
            .checked
            .program
            .holes
            .holes
            .iter()
            .map(|h| h.learned.as_ref().map(|l| l.value))
            .collect()
    }

    fn explain_pixel(&self, x: u32, y: u32, cancel: &AtomicBool) -> Result<Vec<Output>, Reported> {
        let (_, scene) = self.scene()?;
        let pref = self.pref()?;
        let program = self.compiled.checked.program.clone();
        let sources = self.compiled.sources.clone();
        let values = self.learned_values();
        let Some(explained) = job::run(cancel, move |stop| {
            let fields = Cancellable::new(scene, stop.clone());
            explain::explain_pixel(&program, &sources, pref, &fields, &values, x, y)
                .map(|e| e.prose())
        }) else {
            return Ok(interrupted("no explanation was made"));
        };
        let prose = explained.map_err(|d| self.reported(vec![d]))?;
        Ok(vec![Output::Text(prose)])
    }

    fn explain_demos(&self, cancel: &AtomicBool) -> Result<Vec<Output>, Reported> {
        let pref = self.pref()?;
        if self.demos.is_empty() {
            return Err(Diagnostic::error(
                codes::DEMOS_INVALID,
                "there are no demonstrations to explain",
            )
            .with_hint("add some with `:demo X Y LABEL` or `:demos FILE`")
            .into());
        }
        let program = self.compiled.checked.program.clone();
        let sources = self.compiled.sources.clone();
        let demos = self.demos.clone();
        let scenes = self.scenes.clone();
        let values = self.learned_values();
        let limits = Limits {
            time: self.options.time_limit,
            ..Limits::default()
        };
        let Some(explained) = job::run(cancel, move |stop| {
            explain::explain_demos_cancellable(
                &program, &sources, pref, &demos, &scenes, &values, &limits, stop,
            )
            .map(|e| e.prose())
        }) else {
            return Ok(interrupted("no explanation was made"));
        };
        let prose = explained.map_err(|d| self.reported(vec![d]))?;
        Ok(vec![Output::Text(prose)])
    }

    // ------------------------------------------------------------------ completion

    /// Words the front end completes: commands, keywords, concept and builtin names,
    /// classes, labels and holes (`?name`).
    pub fn completion_words(&self) -> Vec<String> {
        let program = &self.compiled.checked.program;
        let mut words: Vec<String> = command::COMMANDS.iter().map(|c| c.to_string()).collect();
        words.extend(
            [
                "learn",
                "explain",
                "demos",
                "at",
                "concept",
                "preference",
                "domain",
                "learned",
                "when",
                "otherwise",
                "and",
                "or",
                "not",
                "true",
                "false",
            ]
            .iter()
            .map(|w| w.to_string()),
        );
        words.extend(program.concepts.iter().map(|c| c.name.clone()));
        words.extend(program.builtins.iter().map(|b| b.name.clone()));
        words.extend(program.domain.objects.iter().cloned());
        words.extend(program.domain.terrains.iter().cloned());
        for p in &program.preferences {
            words.push(p.name.clone());
            words.extend(p.labels.iter().cloned());
        }
        words.extend(
            program
                .holes
                .holes
                .iter()
                .map(|h| h.display())
                .filter(|n| n.len() > 1),
        );
        words.sort();
        words.dedup();
        words
    }
}

/// A change of the program computed by [`Session::revise`], not yet made.
struct Revision {
    text: String,
    path: Option<PathBuf>,
    compiled: Compiled,
    /// Set when the domain changed.
    new_domain: Option<NewDomain>,
}

/// The scene set for a new domain and, if the session has a scene, that scene loaded again
/// in it.
struct NewDomain {
    scenes: SceneDirs,
    scene: Option<Result<Arc<Scene>, Diagnostic>>,
}

/// What a command Ctrl-C stopped answers: `what` was not done and what remains.
pub(super) fn interrupted(what: impl Into<String>) -> Vec<Output> {
    vec![Output::Interrupted(what.into())]
}

/// A preview image as PNG bytes (encoding a large one takes a while: not once stopped).
pub(super) fn preview_png(image: &image::RgbImage, stop: &Cancel) -> Result<Vec<u8>, Diagnostic> {
    stop.check()?;
    png_bytes(image)
        .map_err(|e| Diagnostic::error(codes::SCENE_IO, format!("cannot encode the preview: {e}")))
}

fn learn_summary(r: &LearnResult) -> String {
    let mut out = format!(
        "learned `{}`: {} of {} demonstrations satisfied ({} of {} labelled pixels){}",
        r.preference,
        r.satisfied_demos(),
        r.demos.len(),
        r.satisfied_pixels(),
        r.labelled_pixels,
        if r.solution.optimal {
            ""
        } else {
            "; the solver stopped at its time limit"
        }
    );
    for h in &r.holes {
        let unit = match h.ty {
            Type::Meters => " m",
            Type::Degrees => " deg",
            _ => "",
        };
        out.push_str(&format!("\n  {} = {}{unit}", h.name, number(h.value)));
    }
    for d in r.demos.iter().filter(|d| !d.satisfied()) {
        out.push_str(&format!(
            "\n  not satisfied: {} ({})",
            d.id,
            d.label.as_deref().unwrap_or("mixed labels")
        ));
    }
    out
}
