//! The clause builder: one segment's items become literals with polarity.
//!
//! Takes a [`Segment`] and produces CNF clauses, the label mention (if any) and the words it
//! could not place. It reads left to right with a little state:
//!
//! * a negation ("not", "no", "neither") applies to the next predicate, label or listed
//!   class; "nor" negates what follows it;
//! * a predicate that needs a class ("far from") is *open* and distributes over the classes
//!   that follow, joined by commas, "and" or "or" ("far from the bushes, the pole and the
//!   barricade" → three literals). A negated "or"-list becomes a conjunction (De Morgan:
//!   "not near the car or the pole" means near neither);
//! * "or" between literals puts them in one disjunction; anything else conjoins;
//! * classes before a predicate are its subject ("no person nearby", "no bushes or trees
//!   nearby" — the list shares its negation), also after an open list ("close to the car
//!   and the person is nearby"); a bare terrain is the library's terrain concept ("in the
//!   grass", "is a sidewalk") unless it is the subject of a relation ("the grass is close");
//! * a class list in a clause without a predicate reuses the previous clause's predicate
//!   ("far from the car, but not the pole"), except that a class said not to exist ("no
//!   people", "without cars") or to exist ("there is a car") takes the library's proximity
//!   concept (`not is_close_to(person, ?)`);
//! * a zero-argument predicate's "of …"/"for …" complement ("in the way of the merger") is
//!   reported as not understood, as are unknown words; an unknown noun after a predicate or a
//!   preposition ("next to the curb", "in the shade") or an unknown word after a copula or
//!   coordinated with a predicate ("it is shaded", "flat and dry") is an unknown predicate —
//!   unless a zero-argument concept's name words all occur in it ("in the deep shade" for
//!   `is_in_the_shade`), so that a concept just added to the library is recognised.
//!
//! "too close to X" is `is_close_to(X, ?)` when the library has that concept and
//! `not is_far_away_from(X, ?)` otherwise: the literal follows the words, and the lexicon
//! decides which concept the words name.

use super::labels::LabelWord;
use super::lexicon::{self, Entry, Lexicon};
use super::scan::{Item, Kind};
use super::segment::Segment;
use super::synonyms::{COPULAS, LABEL_FILLER, PREPOSITIONS};
use super::types::{LitArg, Literal, ParamKind, Vocabulary};

/// What one segment says.
#[derive(Debug, Default)]
pub struct SegmentParse {
    pub clauses: Vec<Vec<Literal>>,
    /// The first label mention: which word, whether negated, and its text.
    pub label: Option<(LabelWord, bool, String)>,
    pub unknown: Vec<String>,
    pub unknown_predicates: Vec<String>,
}

/// The last class-taking predicate seen, for elliptic clauses.
#[derive(Debug, Clone, Copy)]
pub struct Ellipsis {
    concept: usize,
    negated: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Conn {
    And,
    Or,
}

#[derive(Debug)]
struct Open {
    concept: usize,
    negated: bool,
    /// Index of the trigger item, for reports.
    at: usize,
    /// The connective in force when the predicate started.
    conn: Conn,
    /// Classes collected for a predicate with several class parameters.
    args: Vec<String>,
    /// How many literals it has produced.
    produced: usize,
    needs_classes: bool,
}

#[derive(Debug)]
struct Subject {
    class: String,
    terrain: bool,
    negated: bool,
    /// Said to exist or not ("no people", "there is a car") rather than to be somewhere.
    existential: bool,
    /// The connective before it in a subject list.
    conn: Conn,
    text: String,
}

struct Builder<'a> {
    vocab: &'a Vocabulary,
    lexicon: &'a Lexicon,
    items: &'a [Item],
    out: SegmentParse,
    pending_neg: Option<String>,
    nor: bool,
    conn: Conn,
    open: Option<Open>,
    subjects: Vec<Subject>,
    saw_trigger: bool,
    is_label_segment: bool,
}

pub fn build(
    segment: &Segment,
    vocab: &Vocabulary,
    lexicon: &Lexicon,
    ellipsis: &mut Option<Ellipsis>,
) -> SegmentParse {
    let is_label_segment = segment
        .items
        .iter()
        .any(|it| matches!(it.entry(), Some(Entry::Label(_))));
    let mut b = Builder {
        vocab,
        lexicon,
        items: &segment.items,
        out: SegmentParse::default(),
        pending_neg: None,
        nor: false,
        conn: Conn::And,
        open: None,
        subjects: Vec::new(),
        saw_trigger: false,
        is_label_segment,
    };
    b.run(ellipsis);
    b.out
}

impl Builder<'_> {
    fn run(&mut self, ellipsis: &mut Option<Ellipsis>) {
        let mut i = 0;
        while i < self.items.len() {
            let item = &self.items[i];
            i = match &item.kind {
                Kind::Known(entry) => self.known(i, entry, ellipsis),
                Kind::Prep => i + 1,
                Kind::Word => self.word_run(i),
            };
        }
        self.close_open();
        self.finish_subjects(ellipsis);
        if let Some(neg) = self.pending_neg.take() {
            self.out.unknown.push(neg);
        }
    }

    /// Handles a known item at `i`; returns the index of the next item to read.
    fn known(&mut self, i: usize, entry: &Entry, ellipsis: &mut Option<Ellipsis>) -> usize {
        match entry {
            Entry::Neg => {
                self.pending_neg = match self.pending_neg.take() {
                    // A double negation cancels.
                    Some(_) => None,
                    None => Some(self.items[i].text.clone()),
                };
            }
            Entry::Nor => {
                self.nor = true;
                self.conn = Conn::And;
            }
            Entry::Or => self.conn = Conn::Or,
            Entry::And | Entry::Comma => self.conn = Conn::And,
            Entry::Hedge | Entry::Boundary { .. } | Entry::Stop => {}
            Entry::Func => {
                if matches!(self.items[i].text.as_str(), "of" | "for")
                    && self.open.as_ref().is_some_and(|o| !o.needs_classes)
                {
                    return self.complement(i);
                }
            }
            Entry::Label(word) => {
                let negated = self.pending_neg.take().is_some();
                if self.out.label.is_none() {
                    self.out.label = Some((*word, negated, self.items[i].text.clone()));
                }
            }
            Entry::Trigger { concept, negated } => self.trigger(i, *concept, *negated, ellipsis),
            Entry::Class { name, terrain } => self.class(i, name, *terrain),
        }
        i + 1
    }

    fn take_negation(&mut self) -> bool {
        let neg = self.pending_neg.take().is_some() || self.nor;
        self.nor = false;
        neg
    }

    fn trigger(
        &mut self,
        i: usize,
        concept: usize,
        negated: bool,
        ellipsis: &mut Option<Ellipsis>,
    ) {
        self.close_open();
        self.saw_trigger = true;
        let negated = negated ^ self.take_negation();
        let needs_classes = self.class_params(concept).next().is_some();
        let conn = std::mem::replace(&mut self.conn, Conn::And);
        if needs_classes {
            *ellipsis = Some(Ellipsis { concept, negated });
        } else {
            self.emit(concept, negated, &[], conn);
        }
        self.open = Some(Open {
            concept,
            negated,
            at: i,
            conn,
            args: Vec::new(),
            produced: 0,
            needs_classes,
        });
    }

    fn class(&mut self, i: usize, name: &str, terrain: bool) {
        // "the car is not close and the person is far": a class that a later predicate takes
        // as its subject ends the open predicate (which takes the subjects before it).
        // "far from the car, no people": "no" starts a new, existential subject.
        let existential_neg =
            matches!(self.pending_neg.as_deref(), Some("no" | "without" | "none"));
        let new_subject = self.open.as_ref().is_some_and(|o| {
            (o.produced > 0 || !self.subjects.is_empty()) && self.subject_of_next_trigger(i)
                || o.produced > 0 && existential_neg
        });
        if new_subject {
            self.close_open();
        }
        let open_for_class = self.open.as_ref().filter(|o| o.needs_classes);
        if let Some(open) = open_for_class {
            let want = self.class_params(open.concept).nth(open.args.len());
            if want.is_some_and(|k| accepts(k, terrain)) {
                self.add_arg(name);
                return;
            }
            // "on the pole", "close to the road": the predicate cannot take this class.
            let phrase = format!(
                "{} {}",
                self.items[open.at].text,
                self.text(self.article_start(i), i)
            );
            self.out.unknown_predicates.push(phrase);
            self.open = None;
            return;
        }
        if self.after_preposition(i) && !terrain {
            // "under the tree": a location relation the library lacks.
            let start = self.preposition_start(i);
            self.unknown_predicate(self.text(start, i));
            return;
        }
        // "the grass is close": the terrain is the subject of a relation, not where we are.
        let subject_of_relation = self.next_trigger(i).is_some_and(|c| {
            Some(c) != self.lexicon.terrain_concept && self.class_params(c).next().is_some()
        });
        if let (true, false, Some(concept)) =
            (terrain, subject_of_relation, self.lexicon.terrain_concept)
        {
            let negated = self.take_negation();
            let conn = std::mem::replace(&mut self.conn, Conn::And);
            self.emit(concept, negated, &[name.to_string()], conn);
            return;
        }
        // "no bushes or trees nearby": a listed subject keeps the list's negation.
        let listed = self.subjects.last().map(|s| (s.negated, s.existential));
        let neg_word = self.pending_neg.take();
        // "no people", "without cars", "there is a car": the class is said to be (or not be)
        // around, which the library's proximity concept expresses.
        let there_is = self.previous_content(i).is_some_and(|j| {
            COPULAS.contains(&self.items[j].text.as_str())
                && j > 0
                && self.items[j - 1].text == "there"
        });
        let existential = there_is
            || matches!(neg_word.as_deref(), Some("no" | "without" | "none"))
            || listed.is_some_and(|(_, e)| e);
        let own = neg_word.is_some() || std::mem::take(&mut self.nor);
        let listed = listed.map(|(n, _)| n);
        let negated = own || listed.unwrap_or(false);
        let conn = std::mem::replace(&mut self.conn, Conn::And);
        self.subjects.push(Subject {
            class: name.to_string(),
            terrain,
            negated,
            existential,
            conn,
            text: self.items[i].text.clone(),
        });
    }

    fn add_arg(&mut self, name: &str) {
        let list_neg = self.pending_neg.take().is_some();
        let nor = std::mem::take(&mut self.nor);
        let Some(open) = self.open.as_mut() else {
            return;
        };
        open.args.push(name.to_string());
        let wanted = self.vocab.concepts[open.concept]
            .params
            .iter()
            .filter(|p| p.is_class())
            .count();
        if open.args.len() < wanted {
            return;
        }
        let negated = if nor { true } else { open.negated ^ list_neg };
        let conn = if open.produced == 0 {
            open.conn
        } else if self.conn == Conn::Or && open.negated {
            Conn::And
        } else {
            self.conn
        };
        let concept = open.concept;
        let args = std::mem::take(&mut open.args);
        open.produced += 1;
        let single = wanted == 1;
        self.conn = Conn::And;
        self.emit(concept, negated, &args, conn);
        if !single {
            self.open = None;
        }
    }

    /// Ends the open predicate; one that found no class takes the subjects before it.
    fn close_open(&mut self) {
        let Some(open) = self.open.take() else {
            return;
        };
        if !open.needs_classes || open.produced > 0 {
            return;
        }
        let kind = self.class_params(open.concept).next();
        let (usable, rest): (Vec<Subject>, Vec<Subject>) = std::mem::take(&mut self.subjects)
            .into_iter()
            .partition(|s| kind.is_some_and(|k| accepts(k, s.terrain)));
        if usable.is_empty() || self.class_params(open.concept).count() != 1 {
            // The subjects stay for the end of the clause, which reports them.
            self.subjects = usable.into_iter().chain(rest).collect();
            let text = &self.items[open.at].text;
            // An unfilled "on"/"in" was a plain preposition ("on a steep slope").
            if !PREPOSITIONS.contains(&text.as_str()) {
                self.out.unknown.push(text.clone());
            }
            return;
        }
        self.subjects = rest;
        for (n, s) in usable.iter().enumerate() {
            let negated = open.negated ^ s.negated;
            let conn = match (n, s.conn) {
                (0, _) => open.conn,
                // A negated "or"-list of subjects is a conjunction (De Morgan).
                (_, Conn::Or) if !negated => Conn::Or,
                _ => Conn::And,
            };
            self.emit(open.concept, negated, std::slice::from_ref(&s.class), conn);
        }
    }

    fn finish_subjects(&mut self, ellipsis: &mut Option<Ellipsis>) {
        let subjects = std::mem::take(&mut self.subjects);
        for s in subjects {
            let elliptic = ellipsis.filter(|e| {
                !self.saw_trigger
                    && self.class_params(e.concept).count() == 1
                    && self
                        .class_params(e.concept)
                        .next()
                        .is_some_and(|k| accepts(k, s.terrain))
            });
            let nearby = self.lexicon.proximity().filter(|&(c, _)| {
                s.existential
                    && self.class_params(c).count() == 1
                    && self
                        .class_params(c)
                        .next()
                        .is_some_and(|k| accepts(k, s.terrain))
            });
            match (nearby, elliptic) {
                (Some((c, negated)), _) => self.emit(c, negated ^ s.negated, &[s.class], Conn::And),
                (None, Some(e)) => {
                    self.emit(e.concept, e.negated ^ s.negated, &[s.class], Conn::And)
                }
                (None, None) => self.out.unknown.push(s.text),
            }
        }
    }

    /// A zero-argument predicate's "of …"/"for …" complement, up to the next predicate, negation,
    /// label or comma: reported whole, since no parameter can hold it.
    fn complement(&mut self, start: usize) -> usize {
        let mut end = start + 1;
        while end < self.items.len() {
            match self.items[end].entry() {
                Some(Entry::Trigger { .. })
                | Some(Entry::Neg)
                | Some(Entry::Label(_))
                | Some(Entry::Comma) => break,
                _ => end += 1,
            }
        }
        self.out.unknown.push(self.text(start, end - 1));
        end
    }

    /// A run of unknown words starting at `start`; returns the index after it.
    fn word_run(&mut self, start: usize) -> usize {
        let mut end = start;
        while end + 1 < self.items.len() && self.items[end + 1].kind == Kind::Word {
            end += 1;
        }
        let next = end + 1;
        let run: Vec<&str> = self.items[start..=end]
            .iter()
            .map(|it| it.text.as_str())
            .collect();
        if self.is_label_segment && run.iter().all(|w| LABEL_FILLER.contains(w)) {
            return next;
        }
        let next_is_class = self
            .next_content(next)
            .is_some_and(|j| matches!(self.items[j].entry(), Some(Entry::Class { .. })));
        let run_text = run.join(" ");
        if next_is_class {
            // A modifier of the class that follows ("the approaching person").
            self.out.unknown.push(run_text);
            return next;
        }
        if let Some(open) = self.open.as_ref().filter(|o| o.needs_classes) {
            // "next to the curb", "far from the fountain": the predicate is known, its
            // argument is not a class of the domain.
            let head = self.items[open.at].text.clone();
            let phrase = format!("{head} {}", self.text(self.article_start(start), end));
            if open.produced == 0 {
                self.open = None;
            }
            self.unknown_predicate(phrase);
            return next;
        }
        if self.after_preposition(start) {
            let phrase = self.text(self.preposition_start(start), end);
            self.unknown_predicate(phrase);
            return next;
        }
        // "it is wet and muddy", "the tiles are flat and dry": coordinated with a predicate.
        let coordinated = self.previous_content(start).is_some_and(|j| {
            matches!(
                self.items[j].entry(),
                Some(Entry::And) | Some(Entry::Or) | Some(Entry::Nor) | Some(Entry::Comma)
            )
        }) && (self.saw_trigger || !self.out.unknown_predicates.is_empty());
        if self.after_copula(start) || coordinated {
            self.unknown_predicate(run_text);
            return next;
        }
        self.out.unknown.push(run_text);
        next
    }

    /// Whether the class at `i` is the subject of a predicate that follows it ("… and the
    /// person is nearby") rather than one more item of the open predicate's list.
    fn subject_of_next_trigger(&self, i: usize) -> bool {
        self.next_trigger(i).is_some()
    }

    /// The concept of a predicate right after the class at `i` (past copulas, hedges and
    /// negations), if any.
    fn next_trigger(&self, i: usize) -> Option<usize> {
        let next = (i + 1..self.items.len()).find(|&j| {
            !matches!(
                self.items[j].entry(),
                Some(Entry::Func) | Some(Entry::Hedge) | Some(Entry::Neg)
            )
        })?;
        match self.items[next].entry() {
            Some(Entry::Trigger { concept, .. }) => Some(*concept),
            _ => None,
        }
    }

    /// A predicate-looking phrase the lexicon did not match. If a concept without class
    /// parameters has all its name words in it, in order ("in the shade" for `is_in_shade`,
    /// "between the parking lines" for `is_between_lines`), it is that concept and its other
    /// content words are reported as unknown; otherwise the phrase is an unknown predicate.
    fn unknown_predicate(&mut self, phrase: String) {
        let words: Vec<&str> = phrase.split_whitespace().collect();
        let found = self.vocab.concepts.iter().enumerate().find_map(|(ci, c)| {
            if c.params.iter().any(|p| p.is_class()) {
                return None;
            }
            let name = lexicon::name_words(&c.name);
            let has_content = name.iter().any(|w| lexicon::is_content(w));
            let used = in_order(&name, &words)?;
            has_content.then_some((ci, used))
        });
        let Some((concept, used)) = found else {
            self.out.unknown_predicates.push(phrase);
            self.pending_neg = None;
            return;
        };
        let extra: Vec<&str> = words
            .iter()
            .enumerate()
            .filter(|(k, w)| !used.contains(k) && lexicon::is_content(w))
            .map(|(_, w)| *w)
            .collect();
        if !extra.is_empty() {
            self.out.unknown.push(extra.join(" "));
        }
        let negated = self.take_negation();
        let conn = std::mem::replace(&mut self.conn, Conn::And);
        self.saw_trigger = true;
        self.emit(concept, negated, &[], conn);
    }

    fn next_content(&self, from: usize) -> Option<usize> {
        (from..self.items.len()).find(|&j| {
            !matches!(
                self.items[j].entry(),
                Some(Entry::Func) | Some(Entry::Hedge)
            )
        })
    }

    /// The index of the nearest item before `i` that is not an article or hedge.
    fn previous_content(&self, i: usize) -> Option<usize> {
        (0..i).rev().find(|&j| {
            !(matches!(self.items[j].entry(), Some(Entry::Hedge))
                || matches!(
                    self.items[j].text.as_str(),
                    "the" | "a" | "an" | "some" | "any"
                ))
        })
    }

    fn after_preposition(&self, i: usize) -> bool {
        self.previous_content(i)
            .is_some_and(|j| self.items[j].kind == Kind::Prep)
    }

    fn preposition_start(&self, i: usize) -> usize {
        self.previous_content(i).unwrap_or(i)
    }

    fn after_copula(&self, i: usize) -> bool {
        let mut j = self.previous_content(i);
        if let Some(k) = j.filter(|&k| self.items[k].is(&Entry::Neg)) {
            j = self.previous_content(k);
        }
        j.is_some_and(|k| COPULAS.contains(&self.items[k].text.as_str()))
    }

    /// Where the noun phrase ending in the word at `i` starts, counting its articles.
    fn article_start(&self, i: usize) -> usize {
        let mut s = i;
        while s > 0
            && matches!(
                self.items[s - 1].text.as_str(),
                "the" | "a" | "an" | "some" | "any"
            )
        {
            s -= 1;
        }
        s
    }

    fn text(&self, from: usize, to: usize) -> String {
        self.items[from..=to.max(from)]
            .iter()
            .map(|it| it.text.as_str())
            .collect::<Vec<_>>()
            .join(" ")
    }

    fn class_params(&self, concept: usize) -> impl Iterator<Item = ParamKind> + '_ {
        self.vocab.concepts[concept]
            .params
            .iter()
            .copied()
            .filter(|p| p.is_class())
    }

    fn emit(&mut self, concept: usize, negated: bool, classes: &[String], conn: Conn) {
        let info = &self.vocab.concepts[concept];
        let mut names = classes.iter();
        let args = info
            .params
            .iter()
            .map(|p| match p.is_class().then(|| names.next()).flatten() {
                Some(name) => LitArg::Class(name.clone()),
                None => LitArg::Hole,
            })
            .collect();
        let literal = Literal {
            negated,
            concept: info.name.clone(),
            args,
        };
        match (conn, self.out.clauses.last_mut()) {
            (Conn::Or, Some(last)) => last.push(literal),
            _ => self.out.clauses.push(vec![literal]),
        }
    }
}

/// The positions in `words` where `name`'s words occur in order, articles in the name
/// aside; `None` when some name word is missing.
fn in_order(name: &[String], words: &[&str]) -> Option<Vec<usize>> {
    let mut used = Vec::new();
    let mut from = 0;
    for w in name
        .iter()
        .filter(|w| !matches!(w.as_str(), "the" | "a" | "an"))
    {
        let k = (from..words.len()).find(|&k| words[k] == w)?;
        used.push(k);
        from = k + 1;
    }
    Some(used)
}

fn accepts(kind: ParamKind, terrain: bool) -> bool {
    match kind {
        ParamKind::Object => !terrain,
        ParamKind::Terrain => terrain,
        ParamKind::Class => true,
        ParamKind::Number => false,
    }
}
