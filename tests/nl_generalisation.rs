//! Generalisation: the offline parser on sentences it was not developed on, with different
//! phrasings, label sets and concept libraries, each with its exact expected reading.

use synapse::nl::{
    contingency_vocabulary, ConceptInfo, ExplanationParser, NlError, ParamKind, Parse, RuleParser,
    Vocabulary,
};

fn words(s: &str) -> Vec<String> {
    s.split_whitespace().map(str::to_string).collect()
}

fn with_labels(labels: &str) -> Vocabulary {
    Vocabulary {
        labels: words(labels),
        ..contingency_vocabulary()
    }
}

/// A library that is not the prelude: no `is_far_away_from`, a steepness concept named
/// differently, and a concept the prelude lacks.
fn custom_library() -> Vocabulary {
    use ParamKind::{Number, Object, Terrain};
    Vocabulary {
        concepts: vec![
            ConceptInfo::new("is_on", vec![Terrain], "True where the terrain is t"),
            ConceptInfo::new(
                "is_near",
                vec![Object, Number],
                "True where the nearest o is closer than alpha",
            ),
            ConceptInfo::new(
                "is_steep",
                vec![Number],
                "True where the slope exceeds alpha degrees",
            ),
            ConceptInfo::new("is_shaded", vec![], "True where a tree casts a shadow"),
        ],
        ..with_labels("good bad")
    }
}

fn parse(vocab: &Vocabulary, sentence: &str) -> Parse {
    RuleParser.parse(sentence, vocab, None).unwrap()
}

/// Asserts the label, the CNF (as `.syn` text), the unknown words and the unknown
/// predicates of one sentence.
fn check(
    vocab: &Vocabulary,
    sentence: &str,
    label: Option<&str>,
    cnf: &str,
    unknown: &[&str],
    unknown_predicates: &[&str],
) {
    let p = parse(vocab, sentence);
    assert_eq!(p.label.as_deref(), label, "label of {sentence:?}");
    assert_eq!(p.cnf_text(), cnf, "cnf of {sentence:?}");
    assert_eq!(p.unknown, unknown, "unknown of {sentence:?}");
    assert_eq!(
        p.unknown_predicates, unknown_predicates,
        "unknown predicates of {sentence:?}"
    );
}

fn safe(sentence: &str, label: &str, cnf: &str) {
    check(
        &contingency_vocabulary(),
        sentence,
        Some(label),
        cnf,
        &[],
        &[],
    );
}

#[test]
fn synonyms_of_classes_and_predicates() {
    safe(
        "This spot is fine because it's on the grass and far away from the cars.",
        "safe",
        "is_on(grass) and is_far_away_from(car, ?)",
    );
    safe(
        "Dangerous, it is right next to a pedestrian.",
        "unsafe",
        "is_close_to(person, ?)",
    );
    safe(
        "It is okay since it is far from the people, the posts and the vehicles.",
        "safe",
        "is_far_away_from(person, ?) and is_far_away_from(pole, ?) and is_far_away_from(car, ?)",
    );
    safe(
        "This is bad because it is blocking the entrance.",
        "unsafe",
        "is_in_front_of(entrance, ?)",
    );
    safe(
        "Unsafe because it is in the middle of the path.",
        "unsafe",
        "is_in_the_way()",
    );
    safe(
        "This is fine because it is in the grass, away from the poles.",
        "safe",
        "is_on(grass) and is_far_away_from(pole, ?)",
    );
    safe(
        "It's a sidewalk and no cars are nearby, so it is safe.",
        "safe",
        "is_on(sidewalk) and not is_close_to(car, ?)",
    );
}

#[test]
fn negation_in_its_forms() {
    safe(
        "It is safe since there is no person nearby.",
        "safe",
        "not is_close_to(person, ?)",
    );
    safe(
        "Not a good place to stop because it isn't on the sidewalk.",
        "unsafe",
        "not is_on(sidewalk)",
    );
    safe(
        "It is safe because nobody is around.",
        "safe",
        "not is_close_to(person, ?)",
    );
    safe(
        "Safe, since the ground is flat and it is not blocking the path.",
        "safe",
        "not is_inclined(?) and not is_in_the_way()",
    );
    safe(
        "Unsafe, the car is too close.",
        "unsafe",
        "is_close_to(car, ?)",
    );
}

#[test]
fn contrastive_negations() {
    safe(
        "It is on tiles instead of the road, so it is safe.",
        "safe",
        "is_on(tiles) and not is_on(road)",
    );
    safe(
        "Safe because it is on the sidewalk without any person nearby.",
        "safe",
        "is_on(sidewalk) and not is_close_to(person, ?)",
    );
    safe(
        "Safe as long as nobody walks by.",
        "safe",
        "not is_close_to(person, ?)",
    );
}

#[test]
fn neither_nor_and_disjunctions() {
    safe(
        "Unsafe because it is neither on the sidewalk nor on the grass.",
        "unsafe",
        "not is_on(sidewalk) and not is_on(grass)",
    );
    safe(
        "It is safe as it is on the sidewalk or on tiles.",
        "safe",
        "(is_on(sidewalk) or is_on(tiles))",
    );
    safe(
        "It is not safe since it's close to the stairs or to the wall.",
        "unsafe",
        "(is_close_to(staircase, ?) or is_close_to(wall, ?))",
    );
    // A negated "or"-list means none of them (De Morgan).
    safe(
        "Good spot: not in the way, and not near the stairs or the doors.",
        "safe",
        "not is_in_the_way() and not is_close_to(staircase, ?) and not is_close_to(entrance, ?)",
    );
}

#[test]
fn concessive_clauses_come_first() {
    safe(
        "It is safe although it is fairly close to the wall.",
        "safe",
        "is_close_to(wall, ?)",
    );
    safe(
        "Not safe as it is on the road, even though it is not in front of the staircase.",
        "unsafe",
        "not is_in_front_of(staircase, ?) and is_on(road)",
    );
    safe(
        "It is unsafe since it is on a speedway, even though no one is around.",
        "unsafe",
        "not is_close_to(person, ?) and is_on(speedway)",
    );
}

#[test]
fn hedges_are_not_unknown() {
    safe(
        "The location is fine since it is far enough from the wall and is on tiles.",
        "safe",
        "is_far_away_from(wall, ?) and is_on(tiles)",
    );
    safe(
        "It is unsafe because the slope is too steep.",
        "unsafe",
        "is_inclined(?)",
    );
    safe(
        "It is unsafe because it is on a steep slope.",
        "unsafe",
        "is_inclined(?)",
    );
    safe(
        "Safe, it is on a bricks area a bit far from any barricade.",
        "safe",
        "is_on(bricks) and is_far_away_from(barricade, ?)",
    );
}

#[test]
fn measured_distances_name_the_predicate_not_the_number() {
    safe(
        "It is safe because it is at least 3 meters from the car.",
        "safe",
        "is_far_away_from(car, ?)",
    );
    safe(
        "Unsafe as it is within 2 m of a person.",
        "unsafe",
        "is_close_to(person, ?)",
    );
    safe(
        "Unsafe: less than a meter away from the wall.",
        "unsafe",
        "is_close_to(wall, ?)",
    );
    safe(
        "Safe: far from the person (more than 5 m) and on the sidewalk.",
        "safe",
        "is_far_away_from(person, ?) and is_on(sidewalk)",
    );
    safe(
        "It is safe as far as I can tell, being on the sidewalk.",
        "safe",
        "is_on(sidewalk)",
    );
}

#[test]
fn subjects_of_later_predicates_are_not_list_items() {
    safe(
        "It is unsafe because it is close to the car and the person is not far either.",
        "unsafe",
        "is_close_to(car, ?) and not is_far_away_from(person, ?)",
    );
    safe(
        "It is not only close to the car but also in the way, so unsafe.",
        "unsafe",
        "is_close_to(car, ?) and is_in_the_way()",
    );
    safe(
        "Unsafe since the slope is more than 10 degrees.",
        "unsafe",
        "is_inclined(?)",
    );
}

#[test]
fn subject_lists_share_their_negation() {
    safe(
        "Safe because there are no bushes or trees nearby.",
        "safe",
        "not is_close_to(bush, ?) and not is_close_to(tree, ?)",
    );
    safe(
        "It's safe since there are neither cars nor people around.",
        "safe",
        "not is_close_to(car, ?) and not is_close_to(person, ?)",
    );
    safe(
        "Unsafe since bushes or trees are nearby.",
        "unsafe",
        "(is_close_to(bush, ?) or is_close_to(tree, ?))",
    );
    safe(
        "Unsafe, there's a car right next to it.",
        "unsafe",
        "is_close_to(car, ?)",
    );
}

#[test]
fn position_verbs_and_conditions() {
    safe(
        "Unsafe: a car is parked right next to it.",
        "unsafe",
        "is_close_to(car, ?)",
    );
    safe(
        "It is safe if it is on the sidewalk or the tiles.",
        "safe",
        "(is_on(sidewalk) or is_on(tiles))",
    );
}

#[test]
fn existence_and_separate_subjects() {
    safe(
        "It's safe because the car is not close and the person is far.",
        "safe",
        "not is_close_to(car, ?) and is_far_away_from(person, ?)",
    );
    safe(
        "Stopping here is safe: sidewalk, no people, no cars.",
        "safe",
        "is_on(sidewalk) and not is_close_to(person, ?) and not is_close_to(car, ?)",
    );
    safe(
        "Safe: far from the car, no people.",
        "safe",
        "is_far_away_from(car, ?) and not is_close_to(person, ?)",
    );
    safe("Unsafe, there is a car.", "unsafe", "is_close_to(car, ?)");
}

#[test]
fn obstacles_and_crowds() {
    safe(
        "It is a safe spot since it is located on tiles and there is nothing in the way.",
        "safe",
        "is_on(tiles) and not is_in_the_way()",
    );
    safe(
        "Unsafe because there are people around and it is on the grass.",
        "unsafe",
        "is_close_to(person, ?) and is_on(grass)",
    );
    safe(
        "The place is unsafe since it is steep, even though it is not near any car or person.",
        "unsafe",
        "not is_close_to(car, ?) and not is_close_to(person, ?) and is_inclined(?)",
    );
    safe(
        "This is not unsafe, since it is on the sidewalk.",
        "safe",
        "is_on(sidewalk)",
    );
}

#[test]
fn coordination_and_ellipsis() {
    safe(
        "This is safe because it is far from the bushes and the trees, and not on the grass.",
        "safe",
        "is_far_away_from(bush, ?) and is_far_away_from(tree, ?) and not is_on(grass)",
    );
    safe(
        "It is safe as it is far from the car but not the tree.",
        "safe",
        "is_far_away_from(car, ?) and not is_far_away_from(tree, ?)",
    );
}

#[test]
fn unknown_words_and_predicates_are_reported() {
    let v = contingency_vocabulary();
    check(
        &v,
        "Even if it is a bit far from the tree, this is unsafe because it is in the shade.",
        Some("unsafe"),
        "is_far_away_from(tree, ?)",
        &[],
        &["in the shade"],
    );
    check(
        &v,
        "This is unsafe since it is next to the curb.",
        Some("unsafe"),
        "",
        &[],
        &["next to the curb"],
    );
    check(
        &v,
        "It is safe because it is under a tree.",
        Some("safe"),
        "",
        &[],
        &["under a tree"],
    );
    check(
        &v,
        "Safe because it is far from the pole and the parked car.",
        Some("safe"),
        "is_far_away_from(pole, ?) and is_far_away_from(car, ?)",
        &["parked"],
        &[],
    );
    check(
        &v,
        "Unsafe because it is wet.",
        Some("unsafe"),
        "",
        &[],
        &["wet"],
    );
    // Distance to a terrain is not in the library: the predicate is known, its use is not.
    check(
        &v,
        "It is dangerous to stop here because it is close to the road.",
        Some("unsafe"),
        "",
        &[],
        &["close to the road"],
    );
    check(
        &v,
        "Safe since it is far from the fountain and on the sidewalk.",
        Some("safe"),
        "is_on(sidewalk)",
        &[],
        &["far from the fountain"],
    );
}

#[test]
fn typos_are_corrected_only_when_unambiguous() {
    safe(
        "It is safe since it is on the sidwalk and far from pedestrains.",
        "safe",
        "is_on(sidewalk) and is_far_away_from(person, ?)",
    );
    safe(
        "Unsafe: too clsoe to the barricde.",
        "unsafe",
        "is_close_to(barricade, ?)",
    );
}

#[test]
fn coordinated_unknown_adjectives_are_predicates() {
    let v = contingency_vocabulary();
    check(
        &v,
        "It is unsafe because it is wet and muddy.",
        Some("unsafe"),
        "",
        &[],
        &["wet", "muddy"],
    );
    check(
        &v,
        "Safe, the tiles are flat and dry.",
        Some("safe"),
        "is_on(tiles) and not is_inclined(?)",
        &[],
        &["dry"],
    );
}

#[test]
fn good_bad_labels() {
    let v = with_labels("good bad");
    check(
        &v,
        "This is a good spot because it is on the sidewalk.",
        Some("good"),
        "is_on(sidewalk)",
        &[],
        &[],
    );
    check(
        &v,
        "It is not good as it is too close to the person.",
        Some("bad"),
        "is_close_to(person, ?)",
        &[],
        &[],
    );
    check(
        &v,
        "Bad: in front of the staircase.",
        Some("bad"),
        "is_in_front_of(staircase, ?)",
        &[],
        &[],
    );
    check(
        &v,
        "This looks unsafe because it is close to the car.",
        Some("bad"),
        "is_close_to(car, ?)",
        &[],
        &[],
    );
}

#[test]
fn the_papers_running_examples() {
    let v = with_labels("good bad");
    // Section "Concept Library Update" of the paper.
    check(
        &v,
        "this location is good because it is on the sidewalk, far from the person and the car, and not in the way",
        Some("good"),
        "is_on(sidewalk) and is_far_away_from(person, ?) and is_far_away_from(car, ?) and not is_in_the_way()",
        &[],
        &[],
    );
    // The introduction's drop-off preferences: close to a door, or in the shade.
    check(
        &v,
        "Good since it is in the shade and close to the entrance.",
        Some("good"),
        "is_close_to(entrance, ?)",
        &[],
        &["in the shade"],
    );
    check(
        &v,
        "It should be close to a door.",
        None,
        "is_close_to(entrance, ?)",
        &[],
        &[],
    );
    check(
        &v,
        "bad: blocks the road for other cars",
        Some("bad"),
        "is_in_the_way()",
        &["for other cars"],
        &[],
    );
}

#[test]
fn dropoff_labels() {
    let v = with_labels("dropoff no_dropoff");
    check(
        &v,
        "This is a good dropoff spot since it is on the road and not in front of the entrance.",
        Some("dropoff"),
        "is_on(road) and not is_in_front_of(entrance, ?)",
        &[],
        &[],
    );
    check(
        &v,
        "Not a drop-off location because it is on the grass.",
        Some("no_dropoff"),
        "is_on(grass)",
        &[],
        &[],
    );
    check(
        &v,
        "no_dropoff because it is in the way.",
        Some("no_dropoff"),
        "is_in_the_way()",
        &[],
        &[],
    );
    check(
        &v,
        "It is a fine place to drop off since it is far from the cars.",
        Some("dropoff"),
        "is_far_away_from(car, ?)",
        &[],
        &[],
    );
}

#[test]
fn a_different_concept_library() {
    let v = custom_library();
    // No far concept: "far" reads as the negated opposite.
    check(
        &v,
        "Good because it is far from the car.",
        Some("good"),
        "not is_near(car, ?)",
        &[],
        &[],
    );
    check(
        &v,
        "Bad, since it is steep and shaded.",
        Some("bad"),
        "is_steep(?) and is_shaded()",
        &[],
        &[],
    );
    check(
        &v,
        "Good as it is flat and not too close to the trees.",
        Some("good"),
        "not is_steep(?) and not is_near(tree, ?)",
        &[],
        &[],
    );
}

#[test]
fn label_sets_without_sides() {
    let v = with_labels("high medium low");
    check(
        &v,
        "Medium, because it is on the grass.",
        Some("medium"),
        "is_on(grass)",
        &[],
        &[],
    );
    // "not high" names no single label of three.
    check(
        &v,
        "It is not high since it is on the grass.",
        None,
        "is_on(grass)",
        &["not high"],
        &[],
    );
}

#[test]
fn forced_label_wins_and_must_exist() {
    let v = contingency_vocabulary();
    let p = RuleParser
        .parse("It is safe: on a sidewalk.", &v, Some("unsafe"))
        .unwrap();
    assert_eq!(p.label.as_deref(), Some("unsafe"));
    assert_eq!(p.cnf_text(), "is_on(sidewalk)");
    let err = RuleParser.parse("It is on a sidewalk.", &v, Some("maybe"));
    assert!(matches!(err, Err(NlError::UnknownLabel { .. })));
}

#[test]
fn literals_print_as_syn() {
    let p = parse(
        &contingency_vocabulary(),
        "This is not safe since it is not far from bushes, even though its on a sidewalk.",
    );
    let texts: Vec<Vec<String>> = p
        .cnf
        .iter()
        .map(|c| c.iter().map(ToString::to_string).collect())
        .collect();
    assert_eq!(
        texts,
        vec![
            vec!["is_on(sidewalk)".to_string()],
            vec!["not is_far_away_from(bush, ?)".to_string()]
        ]
    );
}

#[test]
fn json_shape() {
    let p = parse(
        &contingency_vocabulary(),
        "Unsafe since it is in the shade, even though it is on the sidewalk or on tiles.",
    );
    assert_eq!(
        p.to_json().to_string(),
        r#"{"cnf":[["is_on(sidewalk)","is_on(tiles)"]],"label":"unsafe","unknown":[],"unknown_predicates":["in the shade"]}"#
    );
}

#[test]
fn a_concept_added_to_the_library_is_understood_next_time() {
    // Algorithm 2: "in the shade" is unknown, the person defines it, the next sentence uses it.
    let mut v = with_labels("good bad");
    let sentence = "Good because it is in the shade and between the parking lines.";
    let before = parse(&v, sentence);
    assert_eq!(before.cnf_text(), "");
    assert_eq!(
        before.unknown_predicates,
        vec!["in the shade", "between the parking lines"]
    );
    v.concepts.push(ConceptInfo::new(
        "is_in_the_shade",
        vec![],
        "True where a shadow falls",
    ));
    v.concepts.push(ConceptInfo::new(
        "is_between_lines",
        vec![],
        "True between two parking lines",
    ));
    check(
        &v,
        sentence,
        Some("good"),
        "is_in_the_shade() and is_between_lines()",
        &["parking"],
        &[],
    );
    check(
        &v,
        "Bad since it is not in the deep shade.",
        Some("bad"),
        "not is_in_the_shade()",
        &["deep"],
        &[],
    );
}
