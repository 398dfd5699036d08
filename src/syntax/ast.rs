//! The abstract syntax tree, as the parser produces it: every node carries its byte span
//! in the file it came from. Names are not resolved and types are not known yet; holes
//! carry no number until `holes` numbers them.

use std::ops::Range;

pub type Span = Range<usize>;

#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// A parsed `.syn` file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Module {
    pub items: Vec<Item>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Import(Import),
    Domain(Domain),
    Concept(Concept),
    Builtin(Builtin),
    Preference(Preference),
    Learned(Learned),
    /// A definition the parser could not read; its errors are already reported.
    Error(Span),
}

impl Item {
    pub fn span(&self) -> Span {
        match self {
            Item::Import(i) => i.span.clone(),
            Item::Domain(d) => d.span.clone(),
            Item::Concept(c) => c.span.clone(),
            Item::Builtin(b) => b.span.clone(),
            Item::Preference(p) => p.span.clone(),
            Item::Learned(l) => l.span.clone(),
            Item::Error(s) => s.clone(),
        }
    }
}

/// `import prelude` (a library by name) or `import "path/to/file.syn"`.
#[derive(Debug, Clone, PartialEq)]
pub struct Import {
    pub target: ImportTarget,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ImportTarget {
    Library(Ident),
    Path(String, Span),
}

/// `domain { objects a, b  terrains c, d }`: the classes perception can see.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    pub sections: Vec<DomainSection>,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ClassKind {
    Object,
    Terrain,
}

#[derive(Debug, Clone, PartialEq)]
pub struct DomainSection {
    pub kind: ClassKind,
    pub classes: Vec<Ident>,
    pub span: Span,
}

/// A parameter or return type as written: one name, or alternatives `object | terrain`.
#[derive(Debug, Clone, PartialEq)]
pub struct TypeExpr {
    pub alternatives: Vec<Ident>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub name: Ident,
    pub ty: TypeExpr,
}

/// `concept name(params) -> type = body`: a predicate or feature written in the language.
#[derive(Debug, Clone, PartialEq)]
pub struct Concept {
    /// The `///` comments just before the definition.
    pub doc: Option<String>,
    pub name: Ident,
    pub params: Vec<Param>,
    pub ret: Option<TypeExpr>,
    pub body: Expr,
    pub span: Span,
}

/// `builtin name(params) -> type`: a feature implemented in Rust over a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Builtin {
    pub doc: Option<String>,
    pub name: Ident,
    pub params: Vec<Param>,
    pub ret: TypeExpr,
    pub span: Span,
}

/// `preference name -> {labels} { rules }`: a decision list over pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Preference {
    pub doc: Option<String>,
    pub name: Ident,
    pub labels: Vec<Ident>,
    pub rules: Vec<Rule>,
    pub span: Span,
}

/// `result when condition`, or `result otherwise` (condition `None`).
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    pub result: Expr,
    pub condition: Option<Expr>,
    pub span: Span,
}

/// `learned from "demos.toml" { ?d = 2.15 m optimal [1.9 .. 2.4) }`: values that
/// `synapse learn` wrote back for the program's holes.
#[derive(Debug, Clone, PartialEq)]
pub struct Learned {
    pub doc: Option<String>,
    pub source: Option<(String, Span)>,
    pub entries: Vec<LearnedEntry>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LearnedEntry {
    /// The hole's name without `?`.
    pub hole: Ident,
    pub value: Number,
    /// The interval of values that reach the same objective, when known.
    pub optimal: Option<(Number, Number)>,
    /// Whether each end of `optimal` belongs to it (`[1.9 .. 2.4)`); `None` when the
    /// interval was written without brackets.
    pub optimal_closed: Option<(bool, bool)>,
    /// `optimal` (true: the search proved the objective optimal and the interval maximal)
    /// or `within` (false: a time limit cut the search; the range keeps the best
    /// objective found).
    pub proven: bool,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unit {
    Meters,
    Centimeters,
    Degrees,
}

impl Unit {
    pub fn from_suffix(s: &str) -> Option<Unit> {
        match s {
            "m" => Some(Unit::Meters),
            "cm" => Some(Unit::Centimeters),
            "deg" => Some(Unit::Degrees),
            _ => None,
        }
    }

    pub fn suffix(self) -> &'static str {
        match self {
            Unit::Meters => "m",
            Unit::Centimeters => "cm",
            Unit::Degrees => "deg",
        }
    }

    /// Factor to the canonical unit of the dimension (metres, degrees).
    pub fn scale(self) -> f64 {
        match self {
            Unit::Centimeters => 0.01,
            Unit::Meters | Unit::Degrees => 1.0,
        }
    }
}

/// A number literal as written: its text is kept so the formatter does not reformat it.
#[derive(Debug, Clone, PartialEq)]
pub struct Number {
    /// Value in the unit as written (centimetres stay centimetres here).
    pub value: f64,
    pub text: String,
    pub unit: Option<(Unit, Span)>,
    pub span: Span,
}

impl Number {
    /// The value in the dimension's canonical unit (metres or degrees).
    pub fn canonical(&self) -> f64 {
        self.value * self.unit.as_ref().map(|(u, _)| u.scale()).unwrap_or(1.0)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CmpOp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    /// A single `=` where a comparison was meant: parsed so the checker can say so.
    Assign,
}

impl CmpOp {
    /// Whether `x OP y` holds (`=` is read as `==`, which the checker reports).
    #[inline]
    pub fn holds<T: PartialOrd>(self, x: T, y: T) -> bool {
        match self {
            CmpOp::Lt => x < y,
            CmpOp::Le => x <= y,
            CmpOp::Gt => x > y,
            CmpOp::Ge => x >= y,
            CmpOp::Eq | CmpOp::Assign => x == y,
            CmpOp::Ne => x != y,
        }
    }

    /// The operator with its sides swapped: `y OP x` ⇔ `x OP.mirrored() y`.
    pub fn mirrored(self) -> CmpOp {
        match self {
            CmpOp::Lt => CmpOp::Gt,
            CmpOp::Le => CmpOp::Ge,
            CmpOp::Gt => CmpOp::Lt,
            CmpOp::Ge => CmpOp::Le,
            other => other,
        }
    }

    pub fn text(self) -> &'static str {
        match self {
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
            CmpOp::Eq => "==",
            CmpOp::Ne => "!=",
            CmpOp::Assign => "=",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArithOp {
    Add,
    Sub,
    Mul,
    Div,
}

impl ArithOp {
    /// `x OP y`.
    #[inline]
    pub fn apply<T>(self, x: T, y: T) -> T
    where
        T: std::ops::Add<Output = T>
            + std::ops::Sub<Output = T>
            + std::ops::Mul<Output = T>
            + std::ops::Div<Output = T>,
    {
        match self {
            ArithOp::Add => x + y,
            ArithOp::Sub => x - y,
            ArithOp::Mul => x * y,
            ArithOp::Div => x / y,
        }
    }

    pub fn text(self) -> &'static str {
        match self {
            ArithOp::Add => "+",
            ArithOp::Sub => "-",
            ArithOp::Mul => "*",
            ArithOp::Div => "/",
        }
    }
}

/// `?name`, `?` or `?name in lo..hi` as written.
#[derive(Debug, Clone, PartialEq)]
pub struct HoleRef {
    /// `None` for an anonymous `?`.
    pub name: Option<String>,
    pub bounds: Option<(Number, Number)>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    Number(Number),
    Bool(bool),
    /// A parameter, class, label, or a call of a concept without arguments.
    Name(Ident),
    Call {
        callee: Ident,
        args: Vec<Expr>,
    },
    Hole(HoleRef),
    Not(Box<Expr>),
    Neg(Box<Expr>),
    And(Vec<Expr>),
    Or(Vec<Expr>),
    Compare {
        op: CmpOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    Arith {
        op: ArithOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    If {
        cond: Box<Expr>,
        then: Box<Expr>,
        otherwise: Box<Expr>,
    },
    Paren(Box<Expr>),
    /// An expression the parser could not read; its error is already reported.
    Error,
}

impl Expr {
    pub fn new(kind: ExprKind, span: Span) -> Self {
        Expr { kind, span }
    }

    /// Visits this expression and its sub-expressions, parents first.
    pub fn walk<'a>(&'a self, f: &mut impl FnMut(&'a Expr)) {
        f(self);
        match &self.kind {
            ExprKind::Number(_)
            | ExprKind::Bool(_)
            | ExprKind::Name(_)
            | ExprKind::Hole(_)
            | ExprKind::Error => {}
            ExprKind::Call { args, .. } => args.iter().for_each(|a| a.walk(f)),
            ExprKind::Not(e) | ExprKind::Neg(e) | ExprKind::Paren(e) => e.walk(f),
            ExprKind::And(es) | ExprKind::Or(es) => es.iter().for_each(|e| e.walk(f)),
            ExprKind::Compare { lhs, rhs, .. } | ExprKind::Arith { lhs, rhs, .. } => {
                lhs.walk(f);
                rhs.walk(f);
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                cond.walk(f);
                then.walk(f);
                otherwise.walk(f);
            }
        }
    }
}
