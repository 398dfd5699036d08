//! A reader for the small YAML subset of camera calibration files.
//!
//! Takes text; produces a [`Yaml`] tree. Supported: `#` comments, block mappings
//! (`key: value`, `key:` followed by a deeper block or by a list at the same indentation),
//! block sequences (`- item`, including `- - a` nested sequences and `- key: v` items),
//! flow sequences of scalars (`[0, -1, 0]`), plain and quoted scalars. Anything else
//! (anchors, multi-line strings, flow mappings) is an error with its line number, and so
//! is nesting deeper than [`MAX_DEPTH`] (the reader recurses once per level).

/// A parsed YAML value; scalars stay text until asked for as numbers.
#[derive(Debug, Clone, PartialEq)]
pub enum Yaml {
    Null,
    Scalar(String),
    List(Vec<Yaml>),
    Map(Vec<(String, Yaml)>),
}

impl Yaml {
    pub fn get(&self, key: &str) -> Option<&Yaml> {
        match self {
            Yaml::Map(entries) => entries.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Yaml::Scalar(s) => s.trim().parse().ok(),
            _ => None,
        }
    }

    pub fn as_str(&self) -> Option<&str> {
        match self {
            Yaml::Scalar(s) => Some(s),
            _ => None,
        }
    }

    pub fn as_list(&self) -> Option<&[Yaml]> {
        match self {
            Yaml::List(items) => Some(items),
            _ => None,
        }
    }

    /// A list of numbers, or a list of lists of numbers flattened row by row.
    pub fn as_numbers(&self) -> Option<Vec<f64>> {
        let mut out = Vec::new();
        for item in self.as_list()? {
            match item {
                Yaml::List(_) => out.extend(item.as_numbers()?),
                other => out.push(other.as_f64()?),
            }
        }
        Some(out)
    }
}

/// The deepest nesting accepted. Calibration files nest three or four levels; the bound
/// keeps a hostile file (`- - - … 1` repeated 50,000 times) from overflowing the stack,
/// both here and when the tree is dropped.
pub const MAX_DEPTH: usize = 64;

#[derive(Debug, Clone)]
struct Line {
    number: usize,
    indent: usize,
    text: String,
}

/// Parses a YAML document of the supported subset.
pub fn parse_yaml(text: &str) -> Result<Yaml, String> {
    let mut lines = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let content = strip_comment(raw);
        if content.trim().is_empty() {
            continue;
        }
        if content.contains('\t') {
            return Err(format!(
                "line {}: tabs are not allowed in YAML indentation",
                i + 1
            ));
        }
        let indent = content.len() - content.trim_start().len();
        lines.push(Line {
            number: i + 1,
            indent,
            text: content.trim().to_string(),
        });
    }
    if lines.is_empty() {
        return Ok(Yaml::Null);
    }
    let mut parser = Parser {
        lines,
        pos: 0,
        depth: 0,
    };
    let indent = parser.lines[0].indent;
    let value = parser.node(indent)?;
    if let Some(line) = parser.lines.get(parser.pos) {
        return Err(format!("line {}: unexpected indentation", line.number));
    }
    Ok(value)
}

fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    for (i, c) in line.char_indices() {
        match (c, quote) {
            ('"' | '\'', None) => quote = Some(c),
            (q, Some(open)) if q == open => quote = None,
            ('#', None) if i == 0 || line[..i].ends_with(' ') => return &line[..i],
            _ => {}
        }
    }
    line
}

fn is_item(text: &str) -> bool {
    text == "-" || text.starts_with("- ")
}

struct Parser {
    lines: Vec<Line>,
    pos: usize,
    /// How many `node` calls are open: every level of nesting passes through `node`.
    depth: usize,
}

impl Parser {
    fn node(&mut self, indent: usize) -> Result<Yaml, String> {
        if self.depth >= MAX_DEPTH {
            let number = self.lines.get(self.pos).map_or(0, |l| l.number);
            return Err(format!(
                "line {number}: nested more than {MAX_DEPTH} levels deep; a calibration file needs a few"
            ));
        }
        self.depth += 1;
        let value = self.node_inner(indent);
        self.depth -= 1;
        value
    }

    fn node_inner(&mut self, indent: usize) -> Result<Yaml, String> {
        let Some(line) = self.lines.get(self.pos) else {
            return Ok(Yaml::Null);
        };
        if is_item(&line.text) {
            self.list(indent)
        } else if split_key(&line.text).is_some() {
            self.map(indent)
        } else {
            let value = scalar_or_flow(&line.text, line.number)?;
            self.pos += 1;
            Ok(value)
        }
    }

    fn list(&mut self, indent: usize) -> Result<Yaml, String> {
        let mut items = Vec::new();
        while let Some(line) = self.lines.get(self.pos) {
            if line.indent != indent || !is_item(&line.text) {
                break;
            }
            let rest = line.text[1..].trim_start().to_string();
            if rest.is_empty() {
                self.pos += 1;
                match self.lines.get(self.pos) {
                    Some(next) if next.indent > indent => {
                        let deeper = next.indent;
                        items.push(self.node(deeper)?);
                    }
                    _ => items.push(Yaml::Null),
                }
            } else {
                // Re-read the item's content as a line of its own at its column, which
                // handles `- - a` and `- key: value` alike.
                let column = indent + (line.text.len() - rest.len());
                self.lines[self.pos] = Line {
                    number: line.number,
                    indent: column,
                    text: rest,
                };
                items.push(self.node(column)?);
            }
        }
        Ok(Yaml::List(items))
    }

    fn map(&mut self, indent: usize) -> Result<Yaml, String> {
        let mut entries = Vec::new();
        while let Some(line) = self.lines.get(self.pos).cloned() {
            if line.indent != indent || is_item(&line.text) {
                if line.indent > indent {
                    return Err(format!("line {}: unexpected indentation", line.number));
                }
                break;
            }
            let Some((key, value)) = split_key(&line.text) else {
                return Err(format!("line {}: expected `key: value`", line.number));
            };
            let key = unquote(key).to_string();
            self.pos += 1;
            let value = if value.is_empty() {
                match self.lines.get(self.pos) {
                    Some(next) if next.indent > indent => {
                        let deeper = next.indent;
                        self.node(deeper)?
                    }
                    // A sequence may sit at the key's own indentation.
                    Some(next) if next.indent == indent && is_item(&next.text) => {
                        self.list(indent)?
                    }
                    _ => Yaml::Null,
                }
            } else {
                scalar_or_flow(value, line.number)?
            };
            entries.push((key, value));
        }
        Ok(Yaml::Map(entries))
    }
}

/// Splits `key: value` (or `key:`) at the first colon outside quotes.
fn split_key(text: &str) -> Option<(&str, &str)> {
    let mut quote = None;
    for (i, c) in text.char_indices() {
        match (c, quote) {
            ('"' | '\'', None) if i == 0 => quote = Some(c),
            (q, Some(open)) if q == open => quote = None,
            (':', None) => {
                let rest = &text[i + 1..];
                if rest.is_empty() || rest.starts_with(' ') {
                    return Some((text[..i].trim(), rest.trim()));
                }
            }
            _ => {}
        }
    }
    None
}

fn unquote(s: &str) -> &str {
    let s = s.trim();
    for q in ['"', '\''] {
        if s.len() >= 2 && s.starts_with(q) && s.ends_with(q) {
            return &s[1..s.len() - 1];
        }
    }
    s
}

fn scalar_or_flow(text: &str, line: usize) -> Result<Yaml, String> {
    let text = text.trim();
    if let Some(inner) = text.strip_prefix('[') {
        let inner = inner
            .strip_suffix(']')
            .ok_or_else(|| format!("line {line}: unterminated `[`"))?;
        if inner.contains('[') || inner.contains('{') {
            return Err(format!(
                "line {line}: nested flow collections are not supported"
            ));
        }
        let items = inner
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(|s| Yaml::Scalar(unquote(s).to_string()))
            .collect();
        return Ok(Yaml::List(items));
    }
    if text.starts_with('{')
        || text.starts_with('&')
        || text.starts_with('*')
        || text.starts_with('|')
        || text.starts_with('>')
    {
        return Err(format!(
            "line {line}: `{text}` uses YAML features this reader does not support"
        ));
    }
    if text == "~" || text == "null" {
        return Ok(Yaml::Null);
    }
    Ok(Yaml::Scalar(unquote(text).to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nesting_is_bounded() {
        // `- - … 1`: one node per dash, plus the scalar.
        let ok = format!("{}1\n", "- ".repeat(MAX_DEPTH - 1));
        assert!(parse_yaml(&ok).is_ok());
        let deep = format!("{}1\n", "- ".repeat(MAX_DEPTH));
        let err = parse_yaml(&deep).unwrap_err();
        assert!(err.contains("more than 64 levels"), "{err}");
        let hostile = format!("{}1\n", "- ".repeat(50_000));
        assert!(parse_yaml(&hostile).is_err());
        // Nested mappings count the same way.
        let maps: String = (0..100)
            .map(|i| format!("{}k{i}:\n", " ".repeat(i)))
            .collect();
        let err = parse_yaml(&maps).unwrap_err();
        assert!(err.contains("levels deep"), "{err}");
    }
}
