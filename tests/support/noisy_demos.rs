//! Feature-vector demonstrations for the CONTINGENCY domain, drawn by a fixed generator:
//! terrain, slope, in-the-way and ten object distances (some absent), labelled by a simple
//! rule of their own and flipped one time in ten, so that `examples/contingency.syn`
//! misses a fifth or more of them and many conflict. Shared by `tests/explain_demos_conflicts.rs`
//! and `benches/explain_demos.rs` (included with `#[path]`).

use std::collections::BTreeMap;

const OBJECTS: [&str; 10] = [
    "barricade",
    "board",
    "bush",
    "car",
    "entrance",
    "person",
    "pole",
    "staircase",
    "tree",
    "wall",
];
const TERRAINS: [&str; 6] = ["sidewalk", "grass", "speedway", "tiles", "bricks", "road"];

/// xorshift: the same demonstrations on every run.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` demonstrations from `seed`, each as the TOML text of one `[[demo]]`, by id.
pub fn noisy_demos(n: usize, seed: u64) -> BTreeMap<String, String> {
    let mut rng = Rng(seed);
    let mut out = BTreeMap::new();
    for i in 0..n {
        let terrain = TERRAINS[(rng.unit() * 6.0) as usize % 6];
        let in_the_way = rng.unit() < 0.2;
        let slope = rng.unit() * 6.0;
        let mut features = String::new();
        let mut near = false;
        for o in OBJECTS {
            let key = if matches!(o, "entrance" | "staircase") {
                "frontal_distance"
            } else {
                "distance_to"
            };
            if rng.unit() < 0.4 {
                features.push_str(&format!("\"{key}({o})\" = \"absent\"\n"));
            } else {
                let d = rng.unit() * 12.0;
                near |= matches!(o, "person" | "car" | "pole") && d < 2.0;
                features.push_str(&format!("\"{key}({o})\" = {d}\n"));
            }
        }
        let good = matches!(terrain, "sidewalk" | "tiles") && !in_the_way && !near && slope < 3.0;
        let label = if good != (rng.unit() < 0.1) {
            "safe"
        } else {
            "unsafe"
        };
        let id = format!("{i:04}");
        out.insert(
            id.clone(),
            format!(
                "[[demo]]\nid = \"{id}\"\nlabel = \"{label}\"\n\n[demo.features]\n{features}\
                 in_the_way = {in_the_way}\nslope = {slope}\nterrain = \"{terrain}\"\n\n"
            ),
        );
    }
    out
}
