//! Every complete `perception.toml` example in `docs/perception.md` parses.

use std::path::Path;

use synapse::perceive::PerceptionConfig;

#[test]
fn documented_configs_parse() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/perception.md"))
            .unwrap();
    let mut blocks = 0;
    for block in doc.split("```toml\n").skip(1) {
        let text = block.split("```").next().unwrap();
        if !text.contains("[[model]]") {
            continue;
        }
        blocks += 1;
        if let Err(e) = PerceptionConfig::parse(text, Path::new("/cfg/perception.toml")) {
            panic!("{e}\nin:\n{text}");
        }
    }
    assert!(blocks >= 4, "only {blocks} examples found");
}
