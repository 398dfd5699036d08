//! The types of the language.

use std::fmt;

/// A value's type. Every expression is implicitly a function of the queried pixel, so
/// `meters` is "a distance in metres at each pixel".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Type {
    Bool,
    /// A dimensionless number.
    Num,
    Meters,
    Degrees,
    Object,
    Terrain,
    /// The label set of the preference with this index.
    Label(usize),
    /// A bare number or hole whose unit its context has not fixed yet. Only seen during
    /// checking: the checked program never contains it.
    Flex,
    /// Stands for a sub-expression that already has an error, so it reports no more.
    Error,
}

impl Type {
    pub fn is_numeric(self) -> bool {
        matches!(self, Type::Num | Type::Meters | Type::Degrees | Type::Flex)
    }

    pub fn is_class(self) -> bool {
        matches!(self, Type::Object | Type::Terrain)
    }

    /// The type a type name denotes (`meters`, `object`…).
    pub fn from_name(name: &str) -> Option<Type> {
        Some(match name {
            "bool" => Type::Bool,
            "num" => Type::Num,
            "meters" => Type::Meters,
            "degrees" => Type::Degrees,
            "object" => Type::Object,
            "terrain" => Type::Terrain,
            _ => return None,
        })
    }

    pub const NAMES: [&'static str; 6] = ["bool", "num", "meters", "degrees", "object", "terrain"];
}

impl fmt::Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Type::Bool => "bool",
            Type::Num => "num",
            Type::Meters => "meters",
            Type::Degrees => "degrees",
            Type::Object => "object",
            Type::Terrain => "terrain",
            Type::Label(_) => "label",
            Type::Flex => "number",
            Type::Error => "{error}",
        })
    }
}

/// A parameter's type: one type or a union (`object | terrain`, builtins only need it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamType(pub Vec<Type>);

impl ParamType {
    pub fn accepts(&self, t: Type) -> bool {
        t == Type::Error || self.0.contains(&t)
    }

    pub fn single(&self) -> Option<Type> {
        (self.0.len() == 1).then(|| self.0[0])
    }
}

impl fmt::Display for ParamType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<String> = self.0.iter().map(|t| t.to_string()).collect();
        f.write_str(&names.join(" | "))
    }
}
