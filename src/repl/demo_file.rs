//! `:demos save FILE`: the session's demonstrations as a demonstrations file, in the
//! format `demos::load` reads (scene paths absolute, so the file works from anywhere).

use crate::demos::{Demo, DemoFile, DemoKind, DemoSpec};
use crate::diagnostics::{codes, Diagnostic};

pub fn to_toml(demos: &[Demo]) -> Result<String, Diagnostic> {
    let mut file = DemoFile::default();
    for d in demos {
        let mut spec = DemoSpec {
            id: Some(d.id.clone()),
            sentence: d.sentence.clone(),
            weight: (d.weight != 1.0).then_some(d.weight),
            ..DemoSpec::default()
        };
        match &d.kind {
            DemoKind::Features { label, features } => {
                spec.label = Some(label.clone());
                spec.features = Some(features.clone());
            }
            DemoKind::Pixels { scene, pixels, .. } => {
                // A points demonstration has one label; a mask with several is written
                // as one demonstration per label.
                let mut labels: Vec<&str> = pixels.iter().map(|p| p.2.as_str()).collect();
                labels.sort_unstable();
                labels.dedup();
                let scene = scene.canonicalize().unwrap_or_else(|_| scene.clone());
                for (k, label) in labels.iter().enumerate() {
                    let mut one = spec.clone();
                    if labels.len() > 1 {
                        one.id = Some(format!("{}-{}", d.id, k + 1));
                    }
                    one.label = Some(label.to_string());
                    one.scene = Some(scene.display().to_string());
                    one.points = Some(
                        pixels
                            .iter()
                            .filter(|p| p.2 == *label)
                            .map(|p| [p.0, p.1])
                            .collect(),
                    );
                    file.demos.push(one);
                }
                continue;
            }
        }
        file.demos.push(spec);
    }
    toml::to_string(&file).map_err(|e| {
        Diagnostic::error(
            codes::DEMOS_INVALID,
            format!("cannot write the demonstrations: {e}"),
        )
    })
}
