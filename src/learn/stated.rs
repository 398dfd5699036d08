//! Values the demonstrations' sentences state for holes: "keep 3 metres from cars" is
//! evidence that the hole compared with `distance_to(car)` is about 3 m.
//!
//! Takes the demonstrations, the program's domain and holes, and the comparison sites of
//! each hole (`evidence::sites`); produces [`Stated`] values, each tied to one hole. A
//! distance with a class goes to the metre holes compared with a feature of that class; a
//! distance without one, or an angle, to the only hole of its unit (several candidates and
//! no class to tell them apart: the quantity is not used). The value rule prefers a stated
//! value that lies in its hole's optimal interval; learning reports those that do not.

use super::evidence::Site;
use crate::check::program::Program;
use crate::check::types::Type;
use crate::demos::Demo;
use crate::holes::HoleId;
use crate::nl::{quantities, QuantityUnit, Vocabulary};

/// A value a sentence states for a hole.
#[derive(Debug, Clone, PartialEq)]
pub struct Stated {
    /// The hole, as an index into the problem's holes.
    pub hole: usize,
    pub value: f64,
    /// The demonstration whose sentence says it, and the words.
    pub demo: String,
    pub text: String,
}

pub fn stated_values(
    demos: &[Demo],
    program: &Program,
    hole_ids: &[HoleId],
    sites: &[Site],
) -> Vec<Stated> {
    let vocab = Vocabulary {
        objects: program.domain.objects.clone(),
        terrains: program.domain.terrains.clone(),
        ..Vocabulary::default()
    };
    let typed = |unit: QuantityUnit| -> Vec<usize> {
        let want = match unit {
            QuantityUnit::Meters => Type::Meters,
            QuantityUnit::Degrees => Type::Degrees,
        };
        (0..hole_ids.len())
            .filter(|&i| program.holes.holes[hole_ids[i]].ty == want)
            .collect()
    };
    let mut out = Vec::new();
    for demo in demos {
        let Some(sentence) = &demo.sentence else {
            continue;
        };
        for q in quantities(sentence, &vocab) {
            let candidates = typed(q.unit);
            let holes: Vec<usize> = match &q.class {
                Some(class) => candidates
                    .into_iter()
                    .filter(|&h| {
                        sites.iter().any(|s| {
                            s.hole == h
                                && s.features.iter().any(|f| f.class.as_deref() == Some(class))
                        })
                    })
                    .collect(),
                None if candidates.len() == 1 => candidates,
                None => Vec::new(),
            };
            for hole in holes {
                out.push(Stated {
                    hole,
                    value: q.value,
                    demo: demo.id.clone(),
                    text: q.text.clone(),
                });
            }
        }
    }
    out
}
