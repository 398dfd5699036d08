//! The REPL in a real terminal: tmux runs `synapse repl`, the tests type into it and
//! read the screen. Skipped (with a message) when tmux is not installed.

#[path = "repl/tmux.rs"]
mod tmux;

#[path = "support/big_scene.rs"]
mod big_scene;

use std::path::{Path, PathBuf};
use std::time::Duration;

use tmux::{available, cpu_seconds, repl_command, Tmux};

const WAIT: Duration = Duration::from_secs(90);
/// How long an interrupted command may take to say so: it answers within milliseconds,
/// this is for a machine busy with other tests.
const INTERRUPT_WAIT: Duration = Duration::from_secs(30);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn start(dir: &Path) -> Tmux {
    Tmux::start(dir, &repl_command(&root(), dir, "", ""))
}

/// Runs a script from `tests/repl/` (its format is described at the top of each file).
fn run_script(name: &str, dir: &Path) -> Tmux {
    let text = std::fs::read_to_string(root().join("tests/repl").join(name)).unwrap();
    let text = text.replace("{TMP}", &dir.display().to_string());
    let mut t = start(dir);
    for line in text.lines() {
        if let Some(input) = line.strip_prefix(">> ") {
            t.type_text(input);
            t.keys(&["Enter"]);
        } else if let Some(input) = line.strip_prefix("> ") {
            t.enter(input, WAIT);
        } else if let Some(input) = line.strip_prefix("< ") {
            t.wait_prompt(WAIT);
            t.typed();
            t.type_text(input);
        } else if let Some(keys) = line.strip_prefix("key ") {
            t.keys(&keys.split_whitespace().collect::<Vec<_>>());
        } else if let Some(expected) = line.strip_prefix("? ") {
            t.expect(expected, WAIT);
        } else if !(line.starts_with('#') || line.trim().is_empty()) {
            panic!("{name}: cannot read script line {line:?}");
        }
    }
    t
}

#[test]
fn a_whole_session_learns_shows_and_saves() {
    if !available() {
        eprintln!("skipping: tmux is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let _t = run_script("learn_explain_show_save.script", dir.path());
    // The saved program is the learned one and checks on its own.
    let saved = std::fs::read_to_string(dir.path().join("learned.syn")).unwrap();
    assert!(saved.contains("learned from \"repl\""), "{saved}");
    // Learning writes the program back in the canonical layout.
    assert!(
        saved.contains("concept clear_sidewalk = is_on(sidewalk) and not is_in_the_way()"),
        "{saved}"
    );
    assert!(!synapse::load::compile_str("learned.syn", &saved).has_errors());
    assert!(dir.path().join("out/overlay-1.png").exists());
    // History persists across sessions.
    let history = std::fs::read_to_string(dir.path().join("synapse/history")).unwrap();
    assert!(history.contains(":demo 670 348 good"), "{history}");
}

#[test]
fn history_is_there_in_the_next_session() {
    if !available() {
        eprintln!("skipping: tmux is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut t = start(dir.path());
    t.enter(":type depth", WAIT);
    t.expect("depth : meters", WAIT);
    t.enter(":quit", WAIT);
    t.expect("EXIT=0", WAIT);
    drop(t);
    let mut t = start(dir.path());
    // Up arrow brings back the last line of the previous session.
    t.wait_prompt(WAIT);
    t.keys(&["Up", "Up", "Enter"]);
    t.expect("depth : meters", WAIT);
    t.enter(":quit", WAIT);
    t.expect("EXIT=0", WAIT);
}

#[test]
fn ctrl_c_abandons_input_and_cancels_learning() {
    if !available() {
        eprintln!("skipping: tmux is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut t = start(dir.path());
    // An open bracket continues the input; Ctrl-C drops it and gives a fresh prompt.
    t.enter("concept c = (distance_to(car)", WAIT);
    std::thread::sleep(Duration::from_millis(200));
    t.interrupt(WAIT);
    t.enter(":type slope", WAIT);
    t.expect("slope : degrees", WAIT);
    for line in [
        ":load examples/dropoff_sketch.syn",
        ":scene examples/scenes/campus",
        ":demo 500 450 good",
        ":demo 400 300 bad",
    ] {
        t.enter(line, WAIT);
    }
    t.expect("(2 in all)", WAIT);
    // Ctrl-C while `learn` runs: the REPL must survive it (SIGINT reaches the process
    // outside the line editor) and keep the sketch. The solve may also finish first.
    t.enter("learn", WAIT);
    std::thread::sleep(Duration::from_millis(20));
    t.keys(&["C-c"]);
    t.enter(":type slope", WAIT);
    t.expect("slope : degrees", WAIT);
    let screen = t.screen();
    assert!(
        screen.contains("interrupted: nothing was learned; the program keeps its previous values")
            || screen.contains("2 of 2 demonstrations satisfied"),
        "{screen}"
    );
    t.enter(":quit!", WAIT);
    t.expect("EXIT=0", WAIT);
}

/// Small deterministic generator, so a failure can be replayed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

#[test]
fn garbage_at_every_prompt_and_still_exits_0() {
    if !available() {
        eprintln!("skipping: tmux is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut t = start(dir.path());
    let script = std::fs::read_to_string(root().join("tests/repl/garbage.txt")).unwrap();
    let alive = |t: &mut Tmux, n: usize| {
        // Whatever state the last entry left (an unfinished definition waits for more
        // lines), Ctrl-C gives a clean prompt.
        std::thread::sleep(Duration::from_millis(100));
        t.interrupt(WAIT);
        t.enter(&format!(":type {n}"), WAIT);
        t.expect(&format!("{n} : "), WAIT);
    };
    let mut n = 0;
    for line in script.lines().filter(|l| !l.starts_with('#')) {
        t.enter(line, WAIT);
        n += 1;
        alive(&mut t, n);
    }
    // Random bytes: everything but NUL and the keys that leave or suspend the editor
    // (Ctrl-D, Ctrl-Z, Ctrl-\).
    let mut rng = Rng(0x5eed_1234_abcd_0042);
    for _ in 0..40 {
        let len = (rng.next() % 40) as usize + 1;
        let bytes: Vec<u8> = (0..len)
            .map(|_| (rng.next() % 255) as u8 + 1)
            .filter(|b| ![0x04, 0x1a, 0x1c].contains(b))
            .collect();
        t.wait_prompt(WAIT);
        t.typed();
        eprintln!("typing bytes {bytes:02x?}");
        t.type_bytes(&bytes);
        t.keys(&["Enter"]);
        n += 1;
        alive(&mut t, n);
    }
    // Huge input, as one line.
    let huge = "distance_to(car) + ".repeat(250) + "1 at 3 3";
    t.enter(&huge, WAIT);
    n += 1;
    alive(&mut t, n);
    t.enter(":quit", WAIT);
    if t.shows("unsaved changes", Duration::from_secs(2)) {
        t.enter(":quit", WAIT);
    }
    t.expect("EXIT=0", WAIT);
}

/// `(x, y)` of every "Which label does (X, Y) have?" on the screen, in order.
fn questions(screen: &str) -> Vec<(u32, u32)> {
    screen
        .split("Which label does (")
        .skip(1)
        .filter_map(|rest| {
            let (xy, _) = rest.split_once(')')?;
            let (x, y) = xy.split_once(", ")?;
            Some((x.trim().parse().ok()?, y.trim().parse().ok()?))
        })
        .collect()
}

#[test]
fn ask_proposes_a_pixel_takes_the_answer_and_never_repeats_a_skipped_one() {
    if !available() {
        eprintln!("skipping: tmux is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let t = run_script("ask.script", dir.path());
    let screen = t.screen();
    let asked = questions(&screen);
    assert_eq!(asked.len(), 2, "{screen}");
    assert_ne!(asked[0], asked[1], "a skipped pixel was proposed again");
    let (x, y) = asked[1];
    assert!(
        screen.contains(&format!("ask-4: unsafe at ({x}, {y})")),
        "the answer is not the demonstration of the pixel asked: {screen}"
    );
    // The preview marks the pixel: a white ring around it on the overlay.
    for (i, (x, y)) in asked.iter().enumerate() {
        let png = dir.path().join(format!("out/ask-{}.png", i + 1));
        let img = image::open(&png).unwrap().to_rgb8();
        let radius = (img.width().max(img.height()) as f32 / 60.0).max(4.0);
        let ring = |dx: f32, dy: f32| {
            let (px, py) = ((*x as f32 + dx).round(), (*y as f32 + dy).round());
            if px < 0.0 || py < 0.0 || px >= img.width() as f32 || py >= img.height() as f32 {
                return None;
            }
            Some(img.get_pixel(px as u32, py as u32).0)
        };
        let white = [(radius, 0.0), (-radius, 0.0), (0.0, radius), (0.0, -radius)]
            .iter()
            .filter_map(|(dx, dy)| ring(*dx, *dy))
            .filter(|c| *c == [255, 255, 255])
            .count();
        assert!(
            white >= 2,
            "{}: no marker ring around ({x}, {y})",
            png.display()
        );
    }
}

/// Ctrl-C while `:scene` loads a scene that takes seconds: the load stops, the previous
/// scene stays current, and the REPL goes on (also after Ctrl-C at an empty prompt).
#[test]
fn ctrl_c_stops_a_long_scene_load_and_keeps_the_previous_scene() {
    assert!(
        available(),
        "these tests drive the REPL in tmux: install tmux"
    );
    let dir = tempfile::tempdir().unwrap();
    // 24 megapixels and 8 masks: about 5 s to load in a debug build; an optimised build
    // loads that in under a second, so it gets 54 megapixels (about 2 s).
    let (w, h) = if cfg!(debug_assertions) {
        (6000, 4000)
    } else {
        (9000, 6000)
    };
    let big = dir.path().join("big");
    big_scene::write_big_scene(&big, w, h, 8);
    let mut t = start(dir.path());
    t.enter(":load examples/dropoff.syn", WAIT);
    t.enter(":scene examples/scenes/campus", WAIT);
    t.expect("scene examples/scenes/campus: 960×540 pixels", WAIT);
    let load_big = format!(":scene {}", big.display());
    t.enter(&load_big, WAIT);
    std::thread::sleep(Duration::from_millis(300));
    t.keys(&["C-c"]);
    t.expect(
        "interrupted: the scene was not loaded; examples/scenes/campus is still the current scene",
        INTERRUPT_WAIT,
    );
    #[cfg(target_os = "linux")]
    {
        // The load itself stopped (it had seconds to go), not only the wait for it.
        let pid = t.program_pid().expect("the REPL's process");
        let before = cpu_seconds(pid).unwrap();
        std::thread::sleep(Duration::from_secs(2));
        let used = cpu_seconds(pid).unwrap() - before;
        assert!(
            used < 1.0,
            "the REPL used {used:.2} s of CPU in the 2 s after Ctrl-C"
        );
    }
    // Pixels are the campus scene's: (500, 450) is above the big scene's horizon.
    t.enter("terrain at 500 450", WAIT);
    t.expect("sidewalk : terrain", WAIT);
    t.wait_prompt(WAIT);
    t.interrupt(WAIT);
    // Loading again, uninterrupted, gives the whole scene: nothing half-loaded was kept.
    t.enter(&load_big, WAIT);
    let loaded = format!("{w}×{h} pixels");
    t.expect(&loaded, WAIT);
    let screen = t.screen();
    assert_eq!(screen.matches(&loaded).count(), 1, "{screen}");
    t.enter(":quit", WAIT);
    t.expect("EXIT=0", WAIT);
}

/// A sketch and 300 clicks on the campus scene that keep a solver busy for minutes: the
/// exact solver (`exact.syn`, thresholds on one hole each) and z3 (`sums.syn`, sums of
/// holes).
fn write_hard_learning(dir: &Path) {
    let domain = "domain {\n    objects  barricade, board, bush, car, entrance, person, pole, staircase, tree, wall\n    terrains sidewalk, grass, speedway, tiles, bricks, road\n}\n";
    let exact = "preference p -> {good, bad} {\n    good when distance_to(car) > ?a and distance_to(person) > ?b and distance_to(pole) > ?c\n              and distance_to(tree) < ?d and depth < ?e\n    good when distance_to(bush) > ?f and distance_to(wall) < ?g and slope < ?h\n    good when distance_to(board) > ?i and distance_to(entrance) < ?j\n    bad  otherwise\n}\n";
    let sums = "preference p -> {good, bad} {\n    good when distance_to(car) > ?a + ?b and distance_to(person) > ?b + ?c\n              and distance_to(pole) > ?c + ?a and distance_to(tree) < ?d + ?b\n    good when distance_to(bush) > ?e + ?a and distance_to(wall) < ?e + ?c\n    bad  otherwise\n}\n";
    std::fs::write(dir.join("exact.syn"), format!("{domain}\n{exact}")).unwrap();
    std::fs::write(dir.join("sums.syn"), format!("{domain}\n{sums}")).unwrap();
    let mut rng = Rng(0x1ea2_c0de_5eed_0001);
    let mut demos = String::new();
    for label in ["good", "bad"] {
        let points: Vec<String> = (0..150)
            .map(|_| format!("[{}, {}]", rng.next() % 960, 270 + rng.next() % 270))
            .collect();
        demos.push_str(&format!(
            "[[demo]]\nid = \"{label}\"\nlabel = \"{label}\"\nscene = \"{}\"\npoints = [{}]\n\n",
            root().join("examples/scenes/campus").display(),
            points.join(", ")
        ));
    }
    std::fs::write(dir.join("demos.toml"), demos).unwrap();
}

/// Ctrl-C while `learn` runs stops the solver itself, not only the wait for it (the REPL
/// uses no CPU afterwards), and keeps the program as it was: with the exact solver, and
/// with z3, which takes SIGINT for itself while it searches.
#[test]
fn ctrl_c_stops_the_solver_and_keeps_the_previous_program() {
    assert!(
        available(),
        "these tests drive the REPL in tmux: install tmux"
    );
    let dir = tempfile::tempdir().unwrap();
    write_hard_learning(dir.path());
    let command = repl_command(&root(), dir.path(), "", "--time-limit 600");
    let mut t = Tmux::start(dir.path(), &command);
    t.enter(":scene examples/scenes/campus", WAIT);
    for sketch in ["exact.syn", "sums.syn"] {
        t.enter(
            &format!(":load {}", dir.path().join(sketch).display()),
            WAIT,
        );
        t.expect("not learned yet)", WAIT);
        if sketch == "exact.syn" {
            t.enter(
                &format!(":demos {}", dir.path().join("demos.toml").display()),
                WAIT,
            );
            t.expect("(2 in all)", WAIT);
        }
        t.enter("learn", WAIT);
        // Long enough for the search to be under way.
        std::thread::sleep(Duration::from_millis(2500));
        t.keys(&["C-c"]);
        t.expect(
            "interrupted: nothing was learned; the program keeps its previous values",
            INTERRUPT_WAIT,
        );
        #[cfg(target_os = "linux")]
        {
            let pid = t.program_pid().expect("the REPL's process");
            let before = cpu_seconds(pid).unwrap();
            std::thread::sleep(Duration::from_secs(4));
            let used = cpu_seconds(pid).unwrap() - before;
            assert!(
                used < 1.5,
                "{sketch}: the REPL used {used:.2} s of CPU in the 4 s after Ctrl-C"
            );
        }
        t.enter("?a at 0 0", WAIT);
        t.expect("?a has no value yet", WAIT);
    }
    let screen = t.screen();
    assert!(!screen.contains("learned `p`"), "{screen}");
    t.enter(":quit", WAIT);
    t.expect("EXIT=0", WAIT);
}
