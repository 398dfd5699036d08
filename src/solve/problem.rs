//! The data a MaxSMT problem is made of, and the solution both backends return.
//!
//! A [`Problem`] is what partial evaluation leaves behind: numeric holes with hard bounds,
//! weighted soft constraints (residual formulas over the holes only) and optional hard
//! formulas. A [`Solution`] gives one value per hole, the interval around it that keeps the
//! optimum, and which soft constraints the values satisfy. Hole indices in atoms refer to
//! positions in [`Problem::holes`].

use std::time::Duration;

/// A numeric unknown with hard bounds (inclusive; either may be infinite).
#[derive(Debug, Clone, PartialEq)]
pub struct HoleSpec {
    pub name: String,
    pub lo: f64,
    pub hi: f64,
}

impl HoleSpec {
    /// A hole bounded only by the reals.
    pub fn unbounded(name: impl Into<String>) -> Self {
        HoleSpec {
            name: name.into(),
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
        }
    }

    pub fn bounded(name: impl Into<String>, lo: f64, hi: f64) -> Self {
        HoleSpec {
            name: name.into(),
            lo,
            hi,
        }
    }
}

/// What is known about a hole besides the constraints. It never changes the objective: it
/// only chooses a hole's value inside the interval the constraints leave optimal (see
/// `solve::values`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ValueEvidence {
    /// Values of the hole at which some unlabelled pixel of a demonstrated scene changes
    /// label (the other holes where they are), each with the number of pixels it stands
    /// for; sorted by value.
    pub breakpoints: Vec<(f64, f64)>,
    /// How well each value explains the demonstrations' clicks, as a log-likelihood per
    /// segment of the hole's axis: entry `i` holds below breakpoint `i` (and above the one
    /// before), the last entry above the last breakpoint. Empty when there are no clicks.
    pub log_likelihood: Vec<f64>,
    /// Values the demonstrations' sentences state for the hole ("3 metres from cars").
    pub stated: Vec<f64>,
}

impl ValueEvidence {
    /// Total weight of the breakpoints strictly between `a` and `b` (in either order).
    pub fn weight_between(&self, a: f64, b: f64) -> f64 {
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        let from = self.breakpoints.partition_point(|(v, _)| *v <= lo);
        let to = self.breakpoints.partition_point(|(v, _)| *v < hi);
        self.breakpoints[from..to.max(from)]
            .iter()
            .map(|(_, w)| w)
            .sum()
    }
}

/// A comparison operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Cmp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

impl Cmp {
    /// The operator that holds exactly when this one does not.
    pub fn negate(self) -> Cmp {
        match self {
            Cmp::Lt => Cmp::Ge,
            Cmp::Le => Cmp::Gt,
            Cmp::Gt => Cmp::Le,
            Cmp::Ge => Cmp::Lt,
            Cmp::Eq => Cmp::Ne,
            Cmp::Ne => Cmp::Eq,
        }
    }

    /// The operator with its sides swapped (`a < b` ⇔ `b > a`), used when an atom is
    /// divided by a negative coefficient.
    pub fn mirror(self) -> Cmp {
        match self {
            Cmp::Lt => Cmp::Gt,
            Cmp::Le => Cmp::Ge,
            Cmp::Gt => Cmp::Lt,
            Cmp::Ge => Cmp::Le,
            Cmp::Eq => Cmp::Eq,
            Cmp::Ne => Cmp::Ne,
        }
    }

    /// IEEE comparison of two numbers (so anything compared with NaN is false, except `Ne`).
    pub fn holds(self, left: f64, right: f64) -> bool {
        match self {
            Cmp::Lt => left < right,
            Cmp::Le => left <= right,
            Cmp::Gt => left > right,
            Cmp::Ge => left >= right,
            Cmp::Eq => left == right,
            Cmp::Ne => left != right,
        }
    }

    pub fn symbol(self) -> &'static str {
        match self {
            Cmp::Lt => "<",
            Cmp::Le => "<=",
            Cmp::Gt => ">",
            Cmp::Ge => ">=",
            Cmp::Eq => "==",
            Cmp::Ne => "!=",
        }
    }
}

/// `Σ coeff·hole  CMP  constant`. Threshold atoms (the common case) have one term with
/// coefficient 1. The constant may be ±infinity (a feature of an absent object).
#[derive(Debug, Clone, PartialEq)]
pub struct Atom {
    pub terms: Vec<(usize, f64)>,
    pub cmp: Cmp,
    pub constant: f64,
}

impl Atom {
    /// `hole CMP constant`.
    pub fn threshold(hole: usize, cmp: Cmp, constant: f64) -> Atom {
        Atom {
            terms: vec![(hole, 1.0)],
            cmp,
            constant,
        }
    }

    /// The left-hand side at the given hole values.
    pub fn lhs(&self, values: &[f64]) -> f64 {
        self.terms
            .iter()
            .map(|&(h, c)| c * values.get(h).copied().unwrap_or(f64::NAN))
            .sum()
    }

    pub fn eval(&self, values: &[f64]) -> bool {
        self.cmp.holds(self.lhs(values), self.constant)
    }
}

/// A residual formula over the holes.
#[derive(Debug, Clone, PartialEq)]
pub enum Formula {
    Const(bool),
    Atom(Atom),
    Not(Box<Formula>),
    And(Vec<Formula>),
    Or(Vec<Formula>),
}

impl Formula {
    /// Shorthand for a threshold atom `hole CMP constant`.
    pub fn threshold(hole: usize, cmp: Cmp, constant: f64) -> Formula {
        Formula::Atom(Atom::threshold(hole, cmp, constant))
    }

    #[allow(clippy::should_implement_trait)]
    pub fn not(self) -> Formula {
        Formula::Not(Box::new(self))
    }

    /// Truth at concrete hole values (a missing hole reads as NaN, which makes its atoms
    /// false except `!=`).
    pub fn eval(&self, values: &[f64]) -> bool {
        match self {
            Formula::Const(b) => *b,
            Formula::Atom(a) => a.eval(values),
            Formula::Not(f) => !f.eval(values),
            Formula::And(fs) => fs.iter().all(|f| f.eval(values)),
            Formula::Or(fs) => fs.iter().any(|f| f.eval(values)),
        }
    }

    /// Calls `visit` on every atom.
    pub fn for_each_atom(&self, visit: &mut impl FnMut(&Atom)) {
        match self {
            Formula::Const(_) => {}
            Formula::Atom(a) => visit(a),
            Formula::Not(f) => f.for_each_atom(visit),
            Formula::And(fs) | Formula::Or(fs) => fs.iter().for_each(|f| f.for_each_atom(visit)),
        }
    }
}

/// A weighted soft constraint. `tag` is the caller's: typically the index of the first
/// demonstration the (merged) residual came from; the solver only carries it through.
#[derive(Debug, Clone, PartialEq)]
pub struct Soft {
    pub formula: Formula,
    pub weight: u64,
    pub tag: usize,
}

/// Maximise the total weight of satisfied soft constraints subject to the hole bounds and
/// every hard formula.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Problem {
    pub holes: Vec<HoleSpec>,
    pub soft: Vec<Soft>,
    pub hard: Vec<Formula>,
}

impl Problem {
    /// Total weight of all soft constraints (saturating; `solve` rejects overflow).
    pub fn total_weight(&self) -> u64 {
        self.soft
            .iter()
            .fold(0u64, |acc, s| acc.saturating_add(s.weight))
    }

    /// Weight of the soft constraints that hold at `values`, and which ones hold.
    pub fn evaluate(&self, values: &[f64]) -> (u64, Vec<bool>) {
        let satisfied: Vec<bool> = self.soft.iter().map(|s| s.formula.eval(values)).collect();
        let weight = self
            .soft
            .iter()
            .zip(&satisfied)
            .filter(|(_, &ok)| ok)
            .fold(0u64, |acc, (s, _)| acc.saturating_add(s.weight));
        (weight, satisfied)
    }
}

/// Resource limits. The time limit is checked by the exact solver's search loop and
/// enforced on z3 by interrupting it; the memory limit is passed to z3 only (the exact
/// solver's memory is linear in the problem size).
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    pub time: Duration,
    pub memory_mb: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            time: Duration::from_secs(10),
            memory_mb: 2048,
        }
    }
}

/// Which solver to use (or, in a [`Solution`], which one produced it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Backend {
    /// The exact solver when every atom mentions one hole, z3 otherwise.
    Auto,
    /// Branch and bound over cells of the constants (see `solve::exact`).
    Exact,
    /// z3's `Optimize` (MaxSMT over real-valued holes).
    Z3,
}

/// A range of values for one hole. Ends are constants of the problem (or ±infinity);
/// `*_closed` says whether the end itself belongs to the range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
    pub lo_closed: bool,
    pub hi_closed: bool,
}

impl Interval {
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.lo_closed {
            v >= self.lo
        } else {
            v > self.lo
        };
        let below = if self.hi_closed {
            v <= self.hi
        } else {
            v < self.hi
        };
        above && below
    }
}

/// Counters describing how a solution was found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Soft constraints after simplification that the search had to consider.
    pub constraints: usize,
    /// Distinct finite constants over all holes (the grid size is their product).
    pub constants: usize,
    /// Branch-and-bound boxes visited (exact solver).
    pub nodes: u64,
    /// Objective of z3's own model before post-processing, when z3 ran and answered.
    pub z3_objective: Option<u64>,
    /// Why z3 stopped early, in its words, when it did ("max. memory exceeded", "canceled").
    pub z3_reason: Option<String>,
    pub elapsed: Duration,
}

/// The answer of [`crate::solve::solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// One value per hole, chosen inside its interval by the rule in `solve::values`.
    pub values: Vec<f64>,
    /// For each hole, the maximal range of its values (the others fixed) that keeps the
    /// objective reached at `values`.
    pub intervals: Vec<Interval>,
    /// For each hole, the posterior over its interval that its value is the median of
    /// (`solve::posterior`); empty where no evidence was given or none lies inside.
    pub posteriors: Vec<Vec<super::posterior::Segment>>,
    /// Weight of the soft constraints satisfied at `values`.
    pub satisfied_weight: u64,
    pub total_weight: u64,
    /// Per soft constraint (in problem order): does it hold at `values`?
    pub satisfied: Vec<bool>,
    /// True when the solver proved the objective optimal; false after a time limit.
    pub optimal: bool,
    /// True when each interval is the maximal range around its value (the others fixed)
    /// that keeps the objective; false when a time limit stopped widening them, or there
    /// is no grid to widen on (z3 on atoms over several holes).
    pub intervals_maximal: bool,
    /// False only when a time limit hit before any point satisfying the hard formulas was
    /// found; the values are then a best effort.
    pub hard_satisfied: bool,
    /// The backend that produced the answer (never `Auto`).
    pub backend: Backend,
    pub stats: Stats,
}
