//! The vocabulary of the standard prelude and the CONTINGENCY domain, for callers that have
//! no checked program at hand (tests, the golden file, a quick `--says` without a library).
//!
//! The concepts and their meanings are the paper's (`hitl_llm_state.predicate_library`);
//! the doc comments paraphrase its docstrings.

use super::types::{ConceptInfo, ParamKind, Vocabulary};

/// The prelude's six concepts.
pub fn prelude_concepts() -> Vec<ConceptInfo> {
    use ParamKind::{Number, Object, Terrain};
    vec![
        ConceptInfo::new("is_on", vec![Terrain], "True where the terrain is t"),
        ConceptInfo::new(
            "is_far_away_from",
            vec![Object, Number],
            "True where the nearest o is farther than alpha",
        ),
        ConceptInfo::new(
            "is_close_to",
            vec![Object, Number],
            "True where the nearest o is not farther than alpha",
        ),
        ConceptInfo::new(
            "is_in_front_of",
            vec![Object, Number],
            "True where the location falls on o extended by alpha in the map frame",
        ),
        ConceptInfo::new(
            "is_in_the_way",
            vec![],
            "True where all four points 1 m away along the map axes are traversable",
        ),
        ConceptInfo::new(
            "is_inclined",
            vec![Number],
            "True where the elevation gradient is more than alpha degrees",
        ),
    ]
}

/// The prelude over the CONTINGENCY domain with labels `safe`/`unsafe`.
pub fn contingency_vocabulary() -> Vocabulary {
    let words = |s: &str| s.split_whitespace().map(str::to_string).collect::<Vec<_>>();
    Vocabulary {
        concepts: prelude_concepts(),
        objects: words("barricade board bush car entrance person pole staircase tree wall"),
        terrains: words("sidewalk grass speedway tiles bricks road"),
        labels: words("safe unsafe"),
    }
}
