//! The REPL's core without a terminal: every command through `Session::execute`, on the
//! bundled example program and campus scene.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use synapse::repl::{Output, Session, SessionOptions};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn session(out: &Path) -> Session {
    Session::new(SessionOptions {
        out_dir: out.to_path_buf(),
        ..SessionOptions::default()
    })
}

/// Runs one entry and returns everything it printed (without colour).
fn run(s: &mut Session, input: &str) -> String {
    let never = AtomicBool::new(false);
    s.execute(input, &never)
        .iter()
        .map(|o| o.render(false))
        .collect()
}

fn loaded(out: &Path, program: &str) -> Session {
    let mut s = session(out);
    let text = run(&mut s, &format!(":load {}", root().join(program).display()));
    assert!(text.contains("loaded"), "{text}");
    let text = run(
        &mut s,
        &format!(":scene {}", root().join("examples/scenes/campus").display()),
    );
    assert!(text.contains("960×540"), "{text}");
    s
}

#[test]
fn types_of_expressions() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = loaded(dir.path(), "examples/dropoff.syn");
    assert_eq!(
        run(&mut s, ":type distance_to(car)"),
        "distance_to(car) : meters\n"
    );
    assert_eq!(
        run(&mut s, ":type is_on(tiles) and not is_in_the_way()"),
        "is_on(tiles) and not is_in_the_way() : bool\n"
    );
    assert_eq!(run(&mut s, ":type slope"), "slope : degrees\n");
    // A hole takes its type from the program.
    assert_eq!(run(&mut s, ":type ?d_person"), "?d_person : meters\n");
    let err = run(&mut s, ":type distance_to(carr)");
    assert!(err.contains("E0201"), "{err}");
    assert!(err.contains("did you mean `car`"), "{err}");
    assert!(err.contains("<input>"), "{err}");
    let err = run(&mut s, ":type distance_to(");
    assert!(err.contains("E0105"), "{err}");
}

#[test]
fn expressions_and_the_preference_at_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = loaded(dir.path(), "examples/dropoff.syn");
    // (660, 342) is on the sidewalk beside the pole, out of the way: a good drop-off;
    // (400, 300), in the middle of the sidewalk, is not.
    assert_eq!(run(&mut s, "terrain at 660 342"), "sidewalk : terrain\n");
    assert_eq!(run(&mut s, "is_on(sidewalk) at 660 342"), "true : bool\n");
    assert_eq!(run(&mut s, "is_on(tiles) at 660 342"), "false : bool\n");
    assert_eq!(run(&mut s, "at 660 342"), "good (rule 2 of `is_dropoff`)\n");
    assert_eq!(run(&mut s, "at 400 300"), "bad (rule 3 of `is_dropoff`)\n");
    let d = run(&mut s, "distance_to(person) at 660 342");
    assert!(d.ends_with(" m : meters\n"), "{d}");
    // The learned value of a hole is what the program uses.
    assert_eq!(run(&mut s, "?d_person at 0 0"), "2.1 m : meters\n");
    let far = run(&mut s, "distance_to(person) > ?d_person at 660 342");
    assert_eq!(far, "true : bool\n");
    let outside = run(&mut s, "at 960 0");
    assert!(outside.contains("outside the scene"), "{outside}");
}

#[test]
fn definitions_replace_by_name_and_broken_ones_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = loaded(dir.path(), "examples/dropoff.syn");
    assert!(!s.is_dirty());
    let out = run(&mut s, "concept near_car = distance_to(car) < 2 m");
    assert_eq!(out, "defined concept `near_car`\n");
    assert!(s.is_dirty());
    assert_eq!(run(&mut s, ":type near_car"), "near_car : bool\n");
    let out = run(
        &mut s,
        "/// Closer.\nconcept near_car = distance_to(car) < 1 m",
    );
    assert_eq!(out, "redefined concept `near_car`\n");
    assert_eq!(s.text().matches("concept near_car").count(), 1);
    assert!(s
        .text()
        .contains("/// Closer.\nconcept near_car = distance_to(car) < 1 m"));
    // A definition with an error leaves the program as it was.
    let before = s.text().to_string();
    let out = run(&mut s, "concept broken = distance_to(carr) < 2");
    assert!(out.contains("error[E0201/unknown-name]"), "{out}");
    assert_eq!(s.text(), before);
    let out = run(&mut s, "concept half = ");
    assert!(out.contains("E0105"), "{out}");
    assert_eq!(s.text(), before);
    // Redefining the preference changes what pixels get.
    let out = run(
        &mut s,
        "preference is_dropoff -> {good, bad} {\n  good when is_on(sidewalk)\n  bad otherwise\n}",
    );
    // Its holes are gone, so the learned values are now stale: the new warnings show.
    assert!(
        out.starts_with("redefined preference `is_dropoff`\n"),
        "{out}"
    );
    assert!(out.contains("W0405"), "{out}");
    let out = run(&mut s, "concept far_from_car = distance_to(car) > 5 m");
    assert_eq!(
        out, "defined concept `far_from_car`\n",
        "old warnings are not repeated"
    );
    assert_eq!(run(&mut s, "at 660 342"), "good (rule 1 of `is_dropoff`)\n");
    // A new domain re-validates the scene against it.
    let out = run(&mut s, "domain { objects car terrains sidewalk }");
    assert!(out.contains("redefined the domain"), "{out}");
}

#[test]
fn demonstrations_learn_show_and_save() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = loaded(dir.path(), "examples/dropoff_sketch.syn");
    let out = run(&mut s, "at 660 342");
    assert!(out.contains("E0801"), "unfilled holes cannot run: {out}");
    let out = run(&mut s, "explain demos");
    assert!(out.contains("no demonstrations"), "{out}");
    for (demo, n) in [
        (":demo 660 342 good \"on the sidewalk\"", 1),
        (":demo 670 348 good", 2),
        (":demo 400 300 bad", 3),
        (":demo 100 350 bad", 4),
    ] {
        let out = run(&mut s, demo);
        assert!(out.contains(&format!("({n} in all)")), "{out}");
    }
    let out = run(&mut s, ":demo 1 1 maybe");
    assert!(out.contains("E0207"), "{out}");
    let out = run(&mut s, ":demo 5000 1 good");
    assert!(out.contains("outside the scene"), "{out}");
    assert_eq!(s.demos().len(), 4);
    let list = run(&mut s, ":demos");
    assert!(list.contains("repl-1: good at (660, 342)"), "{list}");
    assert!(list.contains("\"on the sidewalk\""), "{list}");

    let out = run(&mut s, "learn");
    assert!(
        out.contains("learned `is_dropoff`: 4 of 4 demonstrations satisfied"),
        "{out}"
    );
    assert!(s.text().contains("learned from \"repl\""), "{}", s.text());
    assert!(!s.compiled().has_errors());
    assert_eq!(run(&mut s, "at 660 342"), "good (rule 2 of `is_dropoff`)\n");
    assert_eq!(run(&mut s, "at 100 350"), "bad (rule 3 of `is_dropoff`)\n");
    let why = run(&mut s, "explain 100 350");
    assert!(why.starts_with("(100, 350) is bad:\n"), "{why}");
    assert!(why.contains("rule 3 gives bad"), "{why}");
    let why = run(&mut s, "explain demos");
    assert!(why.contains("gets 4 of 4 demonstrations right"), "{why}");
    assert!(run(&mut s, "explain 5000 1").contains("outside"));

    let outputs = s.execute(":show", &AtomicBool::new(false));
    let Some(Output::Preview {
        path, map, summary, ..
    }) = outputs.first()
    else {
        panic!("no preview: {}", outputs[0].render(false));
    };
    assert!(path.exists() && path.starts_with(dir.path()));
    assert_eq!((map.width, map.height), (960, 540));
    assert!(
        summary.contains("good") && summary.contains("bad"),
        "{summary}"
    );
    assert!(outputs[0].render(true).contains('▀'));

    // Demonstrations round-trip through a file.
    let demos = dir.path().join("d.toml");
    let out = run(&mut s, &format!(":demos save {}", demos.display()));
    assert!(out.contains("saved 4 demonstrations"), "{out}");
    let mut fresh = loaded(dir.path(), "examples/dropoff_sketch.syn");
    let out = run(&mut fresh, &format!(":demos {}", demos.display()));
    assert!(out.contains("4 demonstrations"), "{out}");
    assert_eq!(fresh.demos(), s.demos());

    // :save writes the learned program, which checks on its own.
    let saved = dir.path().join("learned.syn");
    assert!(s.is_dirty());
    let out = run(&mut s, &format!(":save {}", saved.display()));
    assert!(out.starts_with("saved "), "{out}");
    assert!(!s.is_dirty());
    let text = std::fs::read_to_string(&saved).unwrap();
    assert_eq!(text, s.text());
    assert!(!synapse::load::compile_str("l.syn", &text).has_errors());
    let outputs = s.execute(":quit", &AtomicBool::new(false));
    assert!(matches!(outputs[..], [Output::Quit]));
}

#[test]
fn a_cancelled_learn_keeps_the_previous_program() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = loaded(dir.path(), "examples/dropoff_sketch.syn");
    run(&mut s, ":demo 660 342 good");
    run(&mut s, ":demo 400 300 bad");
    let before = s.text().to_string();
    let cancel = AtomicBool::new(false);
    // Cancel from another thread while the learner runs (or before it starts: either way
    // the wait must end and the program stay as it was).
    let outputs = std::thread::scope(|scope| {
        scope.spawn(|| cancel.store(true, std::sync::atomic::Ordering::SeqCst));
        loop {
            if cancel.load(std::sync::atomic::Ordering::SeqCst) {
                break s.execute("learn", &cancel);
            }
            std::thread::yield_now();
        }
    });
    let text: String = outputs.iter().map(|o| o.render(false)).collect();
    assert_eq!(
        text,
        "interrupted: nothing was learned; the program keeps its previous values\n"
    );
    assert_eq!(s.text(), before);
    assert!(!s.is_dirty());
    // The session is still usable, and learning without a cancel works.
    let out = run(&mut s, "learn");
    assert!(out.contains("2 of 2 demonstrations satisfied"), "{out}");
}

/// Ctrl-C (the flag set) stops every long command: it answers only that it was
/// interrupted and what was not done, and the session is exactly as it was before it.
#[test]
fn every_long_command_is_interrupted_and_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = loaded(dir.path(), "examples/dropoff.syn");
    run(&mut s, ":demo 660 342 good");
    run(&mut s, ":demo 400 300 bad");
    let demos = dir.path().join("d.toml");
    run(&mut s, &format!(":demos save {}", demos.display()));
    let campus = root().join("examples/scenes/campus");
    let scene_kept = format!(
        "the scene was not loaded; {} is still the current scene",
        campus.display()
    );
    let sketch = root().join("examples/dropoff_sketch.syn");
    let not_loaded = format!(
        "{} was not loaded; the program is unchanged",
        sketch.display()
    );
    let commands: Vec<(String, &str)> = vec![
        (format!(":scene {}", campus.display()), &scene_kept),
        (format!(":load {}", sketch.display()), &not_loaded),
        (
            "concept near_car = distance_to(car) < 2 m".into(),
            "nothing was defined; the program is unchanged",
        ),
        (
            ":says \"safe since it is on a sidewalk\"".into(),
            "the sentence was not merged; the program is unchanged",
        ),
        (
            format!(":demos {}", demos.display()),
            "no demonstrations were added (2 as before)",
        ),
        (
            "learn".into(),
            "nothing was learned; the program keeps its previous values",
        ),
        (":ask".into(), "nothing was asked; the program is unchanged"),
        (":show".into(), "no overlay was made"),
        ("at 660 342".into(), "the value was not computed"),
        (
            "distance_to(car) at 660 342".into(),
            "the value was not computed",
        ),
        (":type slope".into(), "the expression was not checked"),
        ("explain 660 342".into(), "no explanation was made"),
        ("explain demos".into(), "no explanation was made"),
    ];
    let text = s.text().to_string();
    let interrupted = AtomicBool::new(true);
    for (command, said) in &commands {
        let outputs = s.execute(command, &interrupted);
        match &outputs[..] {
            [Output::Interrupted(m)] => assert_eq!(m, said, "{command}"),
            _ => panic!(
                "{command}: {}",
                outputs.iter().map(|o| o.render(false)).collect::<String>()
            ),
        }
        assert_eq!(s.text(), text, "{command}");
        assert!(!s.is_dirty(), "{command}");
        assert_eq!(s.demos().len(), 2, "{command}");
        assert!(!s.is_asking(), "{command}");
    }
    assert!(!dir.path().join("overlay-1.png").exists());
    // Everything still works, on the same program and scene.
    assert_eq!(run(&mut s, "at 660 342"), "good (rule 2 of `is_dropoff`)\n");
    assert_eq!(run(&mut s, "terrain at 660 342"), "sidewalk : terrain\n");
    let out = run(&mut s, ":show");
    assert!(out.contains("overlay-1.png"), "{out}");
}

#[test]
fn quitting_with_unsaved_changes_warns_first() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    let never = AtomicBool::new(false);
    assert!(matches!(s.execute(":quit", &never)[..], [Output::Quit]));
    run(&mut s, "concept c = true");
    let out = s.execute(":quit", &never);
    assert!(out[0].is_error(), "{}", out[0].render(false));
    assert!(out[0].render(false).contains(":quit!"));
    assert!(matches!(s.execute(":quit!", &never)[..], [Output::Quit]));
    // After a refused :quit, any other command resets the question.
    run(&mut s, ":help");
    assert!(s.execute(":quit", &never)[0].is_error());
    assert!(matches!(s.execute(":quit", &never)[..], [Output::Quit]));
}

#[test]
fn commands_without_a_program_or_scene_say_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    assert!(run(&mut s, "at 1 1").contains("no scene yet"));
    assert!(run(&mut s, "learn").contains("no preference"));
    assert!(run(&mut s, ":show").contains("no scene yet"));
    assert!(run(&mut s, ":save").contains(":save FILE"));
    assert!(run(&mut s, ":load /nonexistent/x.syn").contains("cannot read"));
    assert!(run(&mut s, ":scene /nonexistent").contains("no such directory"));
    assert!(run(&mut s, ":demos /nonexistent.toml").contains("no preference"));
    assert!(run(&mut s, ":frobnicate").contains("unknown command"));
    assert!(run(&mut s, ":help learn").contains("Ctrl-C"));
}

/// Whatever is typed, the session answers and goes on.
#[test]
fn garbage_never_panics() {
    let dir = tempfile::tempdir().unwrap();
    // A copy, and no piece names a relative file: whatever `:save` or `:demos save` the
    // pieces make up must not write into the repository.
    let program = dir.path().join("dropoff.syn");
    std::fs::copy(root().join("examples/dropoff.syn"), &program).unwrap();
    let mut s = session(dir.path());
    run(&mut s, &format!(":load {}", program.display()));
    run(
        &mut s,
        &format!(":scene {}", root().join("examples/scenes/campus").display()),
    );
    let pieces = [
        ":",
        "::",
        ":demo",
        " at ",
        "at",
        "9999999999",
        "-1",
        "?",
        "?d_person",
        "(",
        ")",
        "{",
        "}",
        "\"",
        "concept",
        "preference",
        "domain",
        "learned",
        "->",
        "=",
        "==",
        "when",
        "otherwise",
        "and",
        "not",
        "distance_to(",
        "car",
        "tiles",
        "é",
        "\u{0}",
        "\x1b[A",
        "1e999",
        "0.0.0",
        ":type",
        ":demos save /nonexistent/dir/",
        ":load",
        ":scene",
        "explain",
        "learn",
        ":save /nonexistent/dir/x.syn",
        "\n",
        "///",
        "//",
        "import",
        "import \"nope.syn\"",
    ];
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let never = AtomicBool::new(false);
    for _ in 0..300 {
        let n = (next() % 6) as usize + 1;
        let input: Vec<&str> = (0..n)
            .map(|_| pieces[(next() % pieces.len() as u64) as usize])
            .collect();
        let input = input.join(if next() % 2 == 0 { " " } else { "" });
        if input.trim_start().starts_with(":quit") {
            continue;
        }
        let outputs = s.execute(&input, &never);
        for o in &outputs {
            o.render(true);
        }
    }
    let huge = "distance_to(car) + ".repeat(5000) + "1 at 1 1";
    s.execute(&huge, &never);
    let deep = "(".repeat(10_000);
    s.execute(&format!(":type {deep}"), &never);
    assert_eq!(run(&mut s, ":type slope"), "slope : degrees\n");
}

#[test]
fn sentences_extend_the_sketch() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    run(
        &mut s,
        "domain { objects person, car terrains sidewalk, grass, tiles }",
    );
    run(
        &mut s,
        "preference is_safe -> {safe, unsafe} { unsafe otherwise }",
    );
    let out = run(
        &mut s,
        ":says \"safe since it is on a sidewalk and far from people\"",
    );
    assert_eq!(
        out,
        "added rule 1: when is_on(sidewalk) and is_far_away_from(person, ?d_person)\n"
    );
    assert!(s.is_dirty());
    assert_eq!(run(&mut s, ":type ?d_person"), "?d_person : meters\n");
    let out = run(&mut s, ":says \"safe because it is in the shade\"");
    assert!(out.contains("in the shade"), "{out}");
    assert!(out.contains("define each as a concept"), "{out}");
    assert!(run(&mut s, ":says").contains("usage"));
}
