//! The features of a feature-vector demonstration: which keys name a feature, and which
//! values each feature can take.
//!
//! Takes a demonstration's `[demo.features]` table; accepts it or names the first key
//! whose name or value is wrong. A key is a feature as programs spell it (`slope`,
//! `distance_to(person)`); a value has the feature's type: a terrain class name for
//! `terrain`; `true`/`false` (or 0/1) for the boolean features; a number of metres, at
//! least 0, or `"absent"` for distances and depth; degrees within [0, 90] for `slope`; an
//! id within 0..=255 for `terrain_mark`. Nothing is coerced: `"sidewalk"` is not a
//! distance, `2` is not a boolean, NaN is no measurement at all. Whether a terrain name
//! belongs to the program's domain is checked where the domain is known
//! ([`super::FeatureVector`]).

use std::collections::BTreeMap;

use super::FeatureValue;
use crate::check::closest;
use crate::scene::FeatureKey;

/// What a distance feature may say instead of a number: no such object, infinitely far.
pub const ABSENT: [&str; 2] = ["absent", "inf"];

/// The paper's names for terrain no class describes (`NAT`, not a terrain; `rest`), which
/// `import-ssr` writes for its ids 6 and 7. Unless the domain declares them they equal no
/// terrain class.
pub const UNCLASSIFIED_TERRAINS: [&str; 2] = ["nat", "rest"];

/// The first problem of a features table: the key, what is wrong, and a fix when one is
/// plausible.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureProblem {
    pub key: String,
    pub message: String,
    pub hint: Option<String>,
}

/// Checks every key and value of a features table.
pub fn check(features: &BTreeMap<String, FeatureValue>) -> Result<(), FeatureProblem> {
    for (key, value) in features {
        let problem = |message: String, hint: Option<String>| FeatureProblem {
            key: key.clone(),
            message,
            hint,
        };
        let Some(feature) = FeatureKey::parse(key) else {
            return Err(problem(
                format!("`{key}` is not a feature"),
                Some(match suggestion(key) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => format!("features are written as in programs: {}", spellings()),
                }),
            ));
        };
        // Looked up by its canonical spelling, so `distance_to( car )` would never be read.
        let canonical = feature.to_string();
        if canonical != *key {
            return Err(problem(
                format!("`{key}` is written `{canonical}`"),
                Some(format!("write the key as `\"{canonical}\"`")),
            ));
        }
        check_value(&feature, value).map_err(|(message, hint)| problem(message, hint))?;
    }
    Ok(())
}

/// Checks that the `terrain` value, when there is one, names a class of `terrains` (or is
/// unclassified terrain): `"lava"` is not silently "no terrain".
pub fn check_terrain(
    features: &BTreeMap<String, FeatureValue>,
    terrains: &[String],
) -> Result<(), FeatureProblem> {
    let Some(FeatureValue::Text(name)) = features.get("terrain") else {
        return Ok(());
    };
    if terrains.contains(name) || UNCLASSIFIED_TERRAINS.contains(&name.as_str()) {
        return Ok(());
    }
    let hint = match closest(name, terrains.iter().map(String::as_str)) {
        Some(best) => format!("did you mean \"{best}\"?"),
        None => format!(
            "add `{name}` to the domain's terrains, or write \"nat\" for terrain no class describes"
        ),
    };
    Err(FeatureProblem {
        key: "terrain".into(),
        message: format!(
            "`terrain` is {name:?}, which is not a terrain class of the program's domain ({})",
            terrains.join(", ")
        ),
        hint: Some(hint),
    })
}

type Problem = (String, Option<String>);

fn check_value(feature: &FeatureKey, value: &FeatureValue) -> Result<(), Problem> {
    let shown = show(value);
    match feature {
        FeatureKey::Terrain => match value {
            FeatureValue::Text(_) => Ok(()),
            _ => Err((
                format!("`terrain` is {shown}, but a terrain is a class name"),
                Some("write the class, e.g. `terrain = \"sidewalk\"`".into()),
            )),
        },
        FeatureKey::InTheWay
        | FeatureKey::WithinParkingLines
        | FeatureKey::AvailableParkingLines => match value {
            FeatureValue::Bool(_) => Ok(()),
            FeatureValue::Number(x) if *x == 0.0 || *x == 1.0 => Ok(()),
            _ => Err((
                format!("`{feature}` is {shown}, but it is true or false"),
                Some(format!("write `{feature} = true` or `{feature} = false`")),
            )),
        },
        FeatureKey::DistanceTo(_) | FeatureKey::FrontalDistance(_) | FeatureKey::Depth => {
            match value {
                // +inf is what "absent" means.
                FeatureValue::Number(x) if *x >= 0.0 => Ok(()),
                FeatureValue::Text(t) if ABSENT.contains(&t.as_str()) => Ok(()),
                FeatureValue::Text(t) if strsim::osa_distance(t, "absent") <= 2 => Err((
                    format!("`{feature}` is {shown}, which is not a distance"),
                    Some("did you mean \"absent\" (no such object)?".into()),
                )),
                _ => Err((
                    format!(
                        "`{feature}` is {shown}, but a distance is a number of metres, \
                         at least 0, or \"absent\""
                    ),
                    None,
                )),
            }
        }
        FeatureKey::Slope => match value {
            FeatureValue::Number(x) if (0.0..=90.0).contains(x) => Ok(()),
            _ => Err((
                format!("`slope` is {shown}, but a slope is a number of degrees from 0 to 90"),
                None,
            )),
        },
        FeatureKey::TerrainMark => match value {
            FeatureValue::Number(x) if (0.0..=255.0).contains(x) && x.fract() == 0.0 => Ok(()),
            _ => Err((
                format!("`terrain_mark` is {shown}, but a terrain mark is an id from 0 to 255"),
                None,
            )),
        },
    }
}

/// A value as the file would write it.
fn show(value: &FeatureValue) -> String {
    match value {
        FeatureValue::Bool(b) => b.to_string(),
        FeatureValue::Number(x) if x.is_nan() => "nan".into(),
        FeatureValue::Number(x) => x.to_string(),
        FeatureValue::Text(t) => format!("{t:?}"),
    }
}

const PLAIN: [&str; 7] = [
    "terrain",
    "in_the_way",
    "slope",
    "depth",
    "terrain_mark",
    "within_parking_lines",
    "available_parking_lines",
];

fn spellings() -> String {
    let mut all: Vec<String> = PLAIN.iter().map(|s| format!("`{s}`")).collect();
    all.push("`distance_to(CLASS)`".into());
    all.push("`frontal_distance(OBJECT)`".into());
    all.join(", ")
}

/// The feature a mistyped key most likely meant; a class argument is kept.
fn suggestion(key: &str) -> Option<String> {
    let mut candidates: Vec<String> = PLAIN.iter().map(|s| s.to_string()).collect();
    if let Some((_, rest)) = key.split_once('(') {
        let arg = rest.trim_end_matches(')').trim();
        candidates.push(format!("distance_to({arg})"));
        candidates.push(format!("frontal_distance({arg})"));
    }
    closest(key, candidates.iter().map(String::as_str)).map(str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(key: &str, value: FeatureValue) -> Result<(), FeatureProblem> {
        check(&BTreeMap::from([(key.to_string(), value)]))
    }

    #[test]
    fn values_have_their_features_types() {
        use FeatureValue::{Bool, Number, Text};
        for (key, value) in [
            ("terrain", Text("sidewalk".into())),
            ("in_the_way", Bool(false)),
            ("in_the_way", Number(1.0)),
            ("slope", Number(0.45)),
            ("distance_to(person)", Number(4.3)),
            ("distance_to(person)", Number(f64::INFINITY)),
            ("frontal_distance(entrance)", Text("absent".into())),
            ("terrain_mark", Number(3.0)),
        ] {
            assert_eq!(one(key, value.clone()), Ok(()), "{key} = {value:?}");
        }
        for (key, value) in [
            ("distance_to(person)", Text("sidewalk".into())),
            ("distance_to(person)", Text("absnt".into())),
            ("distance_to(person)", Bool(true)),
            ("distance_to(person)", Number(f64::NAN)),
            ("distance_to(person)", Number(f64::NEG_INFINITY)),
            ("distance_to(person)", Number(-1.0)),
            ("terrain", Number(0.0)),
            ("in_the_way", Number(2.0)),
            ("in_the_way", Text("yes".into())),
            ("slope", Number(f64::NAN)),
            ("terrain_mark", Number(1.5)),
        ] {
            let p = one(key, value.clone()).unwrap_err();
            assert_eq!(p.key, key);
            assert!(p.message.contains(key), "{}", p.message);
        }
    }

    #[test]
    fn keys_are_features_in_their_spelling() {
        let p = one("slpoe", FeatureValue::Number(1.0)).unwrap_err();
        assert_eq!(p.hint.as_deref(), Some("did you mean `slope`?"));
        let p = one("distance_too(car)", FeatureValue::Number(1.0)).unwrap_err();
        assert_eq!(p.hint.as_deref(), Some("did you mean `distance_to(car)`?"));
        let p = one("distance_to( car )", FeatureValue::Number(1.0)).unwrap_err();
        assert!(p.message.contains("`distance_to(car)`"), "{}", p.message);
        let p = one("absent", FeatureValue::Number(1.0)).unwrap_err();
        assert!(p.message.contains("not a feature"), "{}", p.message);
    }
}
