//! Learning from clicks: how close the learned program comes to a truth program as a
//! person gives more demonstrations, and how much answered queries help.
//!
//! `cargo run --release --example click_learning_curve [-- --set dev|held-out|all]
//! [--size WxH]` takes the truth programs under `examples/click_learning/` (`dev/`, used
//! while choosing the value rule, and `held_out/`, not), generates 30 training scenes
//! (seeds 1000…) and 20 held-out scenes (seeds 2000…), labels them with each truth, and
//! learns the truth's preference with its values taken out from
//!
//! * whole masks (every 4th pixel of the truth's label map),
//! * 1 or 5 clicks per scene (`synapse::synthetic::clicks`: labels take turns, pixels
//!   uniform within a label),
//!
//! on the first k = 1, 3, 10, 30 training scenes; and actively: 1 click on each of 3
//! scenes, then q = 5, 10, 20 queries (`synapse::learn::query`) answered by the truth,
//! learning again after each answer. It prints, per truth and regime, the mIOU of the
//! learned program's label maps on the held-out scenes, the learned values next to the
//! truth's, and the learn time; then a summary (min–max over the truths of each set) and
//! the goals, met or not.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use synapse::check::program::Program;
use synapse::demos::{Demo, DemoKind};
use synapse::eval::{evaluate, LabelMap};
use synapse::ir::lower;
use synapse::learn::{learn, query, LearnOptions, LearnResult, QueryOptions};
use synapse::load::compile_str;
use synapse::scene::Scene;
use synapse::scenegen::{generate, SceneSpec};
use synapse::synthetic::{clicks, miou, truth_labels, MemoryScenes};

const TRAIN_SEEDS: u64 = 1000;
const TEST_SEEDS: u64 = 2000;
const KS: [usize; 4] = [1, 3, 10, 30];
const QUERIES: [usize; 3] = [5, 10, 20];
const CLICK_SEED: u64 = 0x5eed;

struct Options {
    sets: Vec<&'static str>,
    size: (u32, u32),
    train: usize,
    test: usize,
    ks: Vec<usize>,
    queries: Vec<usize>,
    /// Print each hole's optimal interval beside its value.
    verbose: bool,
    /// Click regimes are repeated with this many click seeds; rows give the mean.
    seeds: usize,
}

fn main() -> Result<(), String> {
    let options = parse_args(std::env::args().skip(1).collect())?;
    let rows = run(&options)?;
    summary(&rows, &options);
    Ok(())
}

fn run(options: &Options) -> Result<Vec<Row>, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/click_learning");
    let bench = Bench::new(options)?;
    let mut rows: Vec<Row> = Vec::new();
    for set in &options.sets {
        for truth in truths(&root.join(set))? {
            rows.extend(bench.run_truth(set, &truth, options)?);
        }
    }
    Ok(rows)
}

fn parse_args(args: Vec<String>) -> Result<Options, String> {
    let mut options = Options {
        sets: vec!["dev", "held_out"],
        size: (480, 270),
        train: 30,
        test: 20,
        ks: KS.to_vec(),
        queries: QUERIES.to_vec(),
        verbose: false,
        seeds: 3,
    };
    let mut it = args.into_iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--set" => {
                options.sets = match it.next().as_deref() {
                    Some("dev") => vec!["dev"],
                    Some("held-out") | Some("held_out") => vec!["held_out"],
                    Some("all") => vec!["dev", "held_out"],
                    other => return Err(format!("--set dev|held-out|all, not {other:?}")),
                }
            }
            "--size" => {
                let v = it.next().unwrap_or_default();
                let (w, h) = v
                    .split_once('x')
                    .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
                    .ok_or_else(|| format!("--size WxH, not {v:?}"))?;
                options.size = (w, h);
            }
            "--verbose" => options.verbose = true,
            "--seeds" => {
                options.seeds = it
                    .next()
                    .and_then(|n| n.parse().ok())
                    .filter(|n| *n > 0)
                    .ok_or("--seeds N (N ≥ 1)")?
            }
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    Ok(options)
}

/// A truth program and its sketch (the same program with every learned value taken out).
struct Truth {
    name: String,
    truth: Program,
    sketch: Program,
}

fn truths(dir: &Path) -> Result<Vec<Truth>, String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "syn"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|path| {
            let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
            let compiled = compile_str(&path.display().to_string(), &text);
            if compiled.has_errors() {
                return Err(format!("{} does not check", path.display()));
            }
            let truth = compiled.checked.program.clone();
            let mut sketch = truth.clone();
            for hole in &mut sketch.holes.holes {
                hole.learned = None;
            }
            Ok(Truth {
                name: path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                truth,
                sketch,
            })
        })
        .collect()
}

/// The generated scenes, shared by every truth.
struct Bench {
    scenes: MemoryScenes,
    train: Vec<PathBuf>,
    test: Vec<Arc<Scene>>,
}

impl Bench {
    fn new(options: &Options) -> Result<Bench, String> {
        let (w, h) = options.size;
        let mut scenes = MemoryScenes::default();
        let mut train = Vec::new();
        for i in 0..options.train as u64 {
            let path = PathBuf::from(format!("train-{}", TRAIN_SEEDS + i));
            let scene =
                generate(&SceneSpec::new(w, h, TRAIN_SEEDS + i)).map_err(|e| e.to_string())?;
            scenes.insert(path.clone(), Arc::new(scene));
            train.push(path);
        }
        let test = (0..options.test as u64)
            .map(|i| generate(&SceneSpec::new(w, h, TEST_SEEDS + i)).map(Arc::new))
            .collect::<Result<_, _>>()
            .map_err(|e| e.to_string())?;
        Ok(Bench {
            scenes,
            train,
            test,
        })
    }

    fn run_truth(&self, set: &str, t: &Truth, options: &Options) -> Result<Vec<Row>, String> {
        let labels = &t.truth.preferences[0].labels;
        let train_maps: Vec<LabelMap> = self
            .train
            .iter()
            .map(|p| truth_labels(&t.truth, self.scene(p)))
            .collect::<Result<_, _>>()
            .map_err(|d| d.message)?;
        let test_maps: Vec<LabelMap> = self
            .test
            .iter()
            .map(|s| truth_labels(&t.truth, s))
            .collect::<Result<_, _>>()
            .map_err(|d| d.message)?;
        let truth_values: BTreeMap<String, f64> = t
            .truth
            .holes
            .holes
            .iter()
            .filter_map(|h| Some((h.display(), h.learned.as_ref()?.value)))
            .collect();
        println!(
            "\n== {set}/{} ({} -> {{{}}}); truth {} ==",
            t.name,
            t.truth.preferences[0].name,
            labels.join(", "),
            truth_values
                .iter()
                .map(|(n, v)| format!("{n} {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        println!(
            "  majority label on the held-out scenes: mIOU {:.4}",
            majority_miou(&test_maps, labels.len())
        );
        println!(
            "  {:<10} {:>3} {:>8} {:>8}{:<14} {:>8}  values of the first seed (truth in brackets)",
            "regime", "k", "labelled", "mIOU", " (seeds)", "learn s"
        );
        let mut rows = Vec::new();
        let verbose = options.verbose;
        // One row per regime and k: the mean over click seeds (masks have one seed).
        let mut record = |regime: &str, k: usize, runs: &[(LearnResult, f64)]| {
            let mut ms = Vec::with_capacity(runs.len());
            for (result, _) in runs {
                ms.push(self.held_out_miou(&t.sketch, result, &test_maps)?);
            }
            let mean = ms.iter().sum::<f64>() / ms.len().max(1) as f64;
            let (lo, hi) = min_max(&ms);
            let seconds = runs.iter().map(|r| r.1).sum::<f64>() / runs.len().max(1) as f64;
            let (first, _) = &runs[0];
            let spread = if runs.len() > 1 {
                format!(" ({lo:.3}–{hi:.3})")
            } else {
                String::new()
            };
            println!(
                "  {regime:<10} {k:>3} {:>8} {mean:>8.4}{spread:<14} {seconds:>8.3}  {}",
                first.labelled_pixels,
                describe_values(first, &truth_values, verbose)
            );
            if verbose {
                for (result, _) in &runs[1..] {
                    println!(
                        "  {:>60}  {}",
                        "",
                        describe_values(result, &truth_values, true)
                    );
                }
            }
            rows.push(Row {
                set: set.to_string(),
                truth: t.name.clone(),
                regime: regime.to_string(),
                k,
                miou: mean,
            });
            Ok::<(), String>(())
        };
        for &k in &options.ks {
            let k = k.min(self.train.len());
            let demos = mask_demos(&self.train[..k], &train_maps[..k], 4);
            record("masks/4", k, &[self.learn(&t.sketch, &demos)?])?;
        }
        let seeds: Vec<u64> = (0..options.seeds as u64).map(|i| CLICK_SEED + i).collect();
        for per_scene in [1usize, 5] {
            for &k in &options.ks {
                let k = k.min(self.train.len());
                let runs = seeds
                    .iter()
                    .map(|&seed| {
                        let demos =
                            click_demos(&self.train[..k], &train_maps[..k], per_scene, seed);
                        self.learn(&t.sketch, &demos)
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                record(&format!("clicks {per_scene}"), k, &runs)?;
            }
        }
        let start = 3.min(self.train.len());
        let mut runs: Vec<Vec<(LearnResult, f64)>> = vec![Vec::new(); options.queries.len()];
        for &seed in &seeds {
            let mut demos = click_demos(&self.train[..start], &train_maps[..start], 1, seed);
            let mut asked = 0usize;
            let mut seconds = 0.0;
            for (qi, &q) in options.queries.iter().enumerate() {
                while asked < q {
                    let started = Instant::now();
                    let (result, _) = self.learn(&t.sketch, &demos)?;
                    let proposals = query(
                        &t.sketch,
                        0,
                        &demos,
                        &result,
                        &self.scenes,
                        &self.train[..start],
                        &QueryOptions {
                            count: 1,
                            ..QueryOptions::default()
                        },
                    )
                    .map_err(|d| d.message)?;
                    seconds += started.elapsed().as_secs_f64();
                    let Some(p) = proposals.first() else { break };
                    let scene = self.train[..start]
                        .iter()
                        .position(|s| *s == p.scene)
                        .ok_or("a query outside the demonstrated scenes")?;
                    let map = &train_maps[scene];
                    let label = map.pixels[p.y as usize * map.width + p.x as usize] as usize;
                    demos.push(point_demo(
                        &p.scene,
                        &format!("query-{asked}"),
                        p.x,
                        p.y,
                        &map.labels[label],
                    ));
                    asked += 1;
                }
                let (result, s) = self.learn(&t.sketch, &demos)?;
                runs[qi].push((result, seconds + s));
            }
        }
        for (qi, &q) in options.queries.iter().enumerate() {
            record(&format!("active {start}+"), q, &runs[qi])?;
        }
        Ok(rows)
    }

    fn scene(&self, path: &Path) -> &Scene {
        self.scenes
            .get(path)
            .map(|s| s.as_ref())
            .unwrap_or_else(|| unreachable!())
    }

    fn learn(&self, sketch: &Program, demos: &[Demo]) -> Result<(LearnResult, f64), String> {
        let started = Instant::now();
        let result = learn(sketch, 0, demos, &self.scenes, &LearnOptions::default())
            .map_err(|d| d.message)?;
        Ok((result, started.elapsed().as_secs_f64()))
    }

    fn held_out_miou(
        &self,
        sketch: &Program,
        result: &LearnResult,
        truths: &[LabelMap],
    ) -> Result<f64, String> {
        let lowered = lower(sketch, 0).map_err(|d| d.message)?;
        let mut values = vec![None; sketch.holes.len()];
        for hole in &result.holes {
            values[hole.id] = Some(hole.value);
        }
        let predicted: Vec<LabelMap> = self
            .test
            .iter()
            .map(|s| evaluate(&lowered, s.as_ref(), &values))
            .collect::<Result<_, _>>()
            .map_err(|d| d.message)?;
        Ok(miou(&predicted, truths, lowered.labels.len()))
    }
}

fn point_demo(scene: &Path, id: &str, x: u32, y: u32, label: &str) -> Demo {
    Demo {
        id: id.to_string(),
        sentence: None,
        weight: 1.0,
        kind: DemoKind::Pixels {
            scene: scene.to_path_buf(),
            pixels: vec![(x, y, label.to_string())],
            mask: None,
        },
    }
}

/// The learned values, with the truth's in brackets (and the optimal intervals).
fn describe_values(result: &LearnResult, truth: &BTreeMap<String, f64>, intervals: bool) -> String {
    result
        .holes
        .iter()
        .map(|h| {
            let iv = h.interval;
            let interval = if intervals {
                format!(
                    " {}{:.2}..{:.2}{}",
                    if iv.lo_closed { "[" } else { "(" },
                    iv.lo,
                    iv.hi,
                    if iv.hi_closed { "]" } else { ")" }
                )
            } else {
                String::new()
            };
            format!(
                "{} {:.2} [{}]{interval}",
                h.name,
                h.value,
                truth.get(&h.name).copied().unwrap_or(f64::NAN)
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn click_demos(scenes: &[PathBuf], maps: &[LabelMap], per_scene: usize, seed: u64) -> Vec<Demo> {
    let mut demos = Vec::new();
    for (i, (scene, map)) in scenes.iter().zip(maps).enumerate() {
        for (j, (x, y, label)) in clicks(map, i, per_scene, seed).into_iter().enumerate() {
            demos.push(point_demo(
                scene,
                &format!("{}-{j}", scene.display()),
                x,
                y,
                &map.labels[label],
            ));
        }
    }
    demos
}

fn mask_demos(scenes: &[PathBuf], maps: &[LabelMap], stride: usize) -> Vec<Demo> {
    scenes
        .iter()
        .zip(maps)
        .map(|(scene, map)| {
            let mut pixels = Vec::new();
            for y in (0..map.height).step_by(stride) {
                for x in (0..map.width).step_by(stride) {
                    let l = map.pixels[y * map.width + x] as usize;
                    if l < map.labels.len() {
                        pixels.push((x as u32, y as u32, map.labels[l].clone()));
                    }
                }
            }
            Demo {
                id: scene.display().to_string(),
                sentence: None,
                weight: 1.0,
                kind: DemoKind::Pixels {
                    scene: scene.clone(),
                    pixels,
                    mask: None,
                },
            }
        })
        .collect()
}

/// mIOU of labelling every held-out pixel with the most common label.
fn majority_miou(truths: &[LabelMap], labels: usize) -> f64 {
    let mut counts = vec![0usize; labels];
    for t in truths {
        for &p in &t.pixels {
            if (p as usize) < labels {
                counts[p as usize] += 1;
            }
        }
    }
    let best = (0..labels).max_by_key(|l| counts[*l]).unwrap_or(0) as u8;
    let predicted: Vec<LabelMap> = truths
        .iter()
        .map(|t| LabelMap {
            pixels: vec![best; t.pixels.len()],
            ..t.clone()
        })
        .collect();
    miou(&predicted, truths, labels)
}

struct Row {
    set: String,
    truth: String,
    regime: String,
    k: usize,
    miou: f64,
}

fn summary(rows: &[Row], options: &Options) {
    let mut regimes: Vec<String> = Vec::new();
    for r in rows {
        if !regimes.contains(&r.regime) {
            regimes.push(r.regime.clone());
        }
    }
    for set in &options.sets {
        println!("\n== summary, {set}: mIOU on held-out scenes, min–max over the truths ==");
        for regime in &regimes {
            let mut ks: Vec<usize> = rows
                .iter()
                .filter(|r| &r.regime == regime && r.set == *set)
                .map(|r| r.k)
                .collect();
            ks.sort_unstable();
            ks.dedup();
            let cells: Vec<String> = ks
                .iter()
                .map(|k| {
                    let ms: Vec<f64> = rows
                        .iter()
                        .filter(|r| &r.regime == regime && r.set == *set && r.k == *k)
                        .map(|r| r.miou)
                        .collect();
                    let (lo, hi) = min_max(&ms);
                    format!("k={k}: {lo:.3}–{hi:.3}")
                })
                .collect();
            println!("  {regime:<10} {}", cells.join("  "));
        }
        let truths: Vec<&String> = {
            let mut t: Vec<&String> = rows
                .iter()
                .filter(|r| r.set == *set)
                .map(|r| &r.truth)
                .collect();
            t.dedup();
            t
        };
        let at = |truth: &str, regime: &str, k: usize| {
            rows.iter()
                .find(|r| r.truth == truth && r.regime == regime && r.k == k && r.set == *set)
                .map(|r| r.miou)
        };
        let all = |f: &dyn Fn(&str) -> Option<bool>| truths.iter().all(|t| f(t).unwrap_or(false));
        let goal = |name: &str, met: bool| {
            println!("  goal {name}: {}", if met { "met" } else { "NOT met" })
        };
        goal(
            "1 click, k=3 >= 0.90",
            all(&|t| Some(at(t, "clicks 1", 3)? >= 0.90)),
        );
        goal(
            "1 click, k=10 >= 0.95",
            all(&|t| Some(at(t, "clicks 1", 10)? >= 0.95)),
        );
        goal(
            "monotone in k (never loses more than 0.02)",
            rows.iter()
                .filter(|r| r.set == *set && !r.regime.starts_with("active"))
                .all(|r| {
                    rows.iter()
                        .filter(|s| {
                            s.set == r.set
                                && s.truth == r.truth
                                && s.regime == r.regime
                                && s.k > r.k
                        })
                        .all(|s| s.miou >= r.miou - 0.02)
                }),
        );
        goal(
            "3 clicks + 10 queries >= 0.97",
            all(&|t| Some(at(t, "active 3+", 10)? >= 0.97)),
        );
        goal(
            "masks, k=1 >= 0.99",
            all(&|t| Some(at(t, "masks/4", 1)? >= 0.99)),
        );
    }
}

fn min_max(xs: &[f64]) -> (f64, f64) {
    xs.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(*x), hi.max(*x))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The whole benchmark at a small size: every truth program checks, every regime
    /// runs, and whole masks already recover the truth closely.
    #[test]
    fn the_benchmark_runs_small() {
        let options = Options {
            sets: vec!["dev", "held_out"],
            size: (240, 135),
            train: 3,
            test: 2,
            ks: vec![1, 3],
            queries: vec![2],
            verbose: false,
            seeds: 1,
        };
        let rows = run(&options).unwrap();
        for set in ["dev", "held_out"] {
            let truths: std::collections::BTreeSet<&str> = rows
                .iter()
                .filter(|r| r.set == set)
                .map(|r| r.truth.as_str())
                .collect();
            assert!(truths.len() >= 3, "{set}: {truths:?}");
        }
        for r in &rows {
            assert!(
                (0.0..=1.0).contains(&r.miou),
                "{}/{} {}",
                r.truth,
                r.regime,
                r.miou
            );
        }
        for r in rows.iter().filter(|r| r.regime == "masks/4" && r.k == 3) {
            assert!(r.miou >= 0.95, "{}: masks at k=3 give {}", r.truth, r.miou);
        }
        assert!(rows.iter().any(|r| r.regime.starts_with("active")));
    }
}
