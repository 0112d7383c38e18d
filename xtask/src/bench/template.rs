//! The report's prose as a template file (`xtask/templates/performance.md`): named blocks of
//! text with `{name}` placeholders, filled by [`Template::block`] and [`Template::phrase`].
//! Refused: a placeholder without a value, a value the block does not use, a stray brace, an
//! unknown or repeated block name.

use std::collections::BTreeMap;

/// The line that starts a block: `<!-- block: NAME -->`.
const MARK: (&str, &str) = ("<!-- block: ", " -->");

/// The blocks of a template, by name.
#[derive(Debug)]
pub(super) struct Template {
    blocks: BTreeMap<String, String>,
}

/// One piece of a block's text: literal text or a placeholder's name.
#[derive(Debug, PartialEq)]
pub(super) enum Piece<'a> {
    Text(&'a str),
    Slot(&'a str),
}

impl Template {
    /// The blocks of `text`: each runs from the line after its marker to the next marker line
    /// (its text includes that last line break); what precedes the first marker is no block.
    pub(super) fn parse(text: &str) -> Result<Template, String> {
        let mut blocks = BTreeMap::new();
        let mut current: Option<(String, usize)> = None;
        let mut at = 0;
        for line in text.split_inclusive('\n') {
            let bare = line.strip_suffix('\n').unwrap_or(line);
            if let Some(name) = bare
                .strip_prefix(MARK.0)
                .and_then(|r| r.strip_suffix(MARK.1))
            {
                if let Some((prev, start)) = current.take() {
                    blocks.insert(prev, text[start..at].to_owned());
                }
                if blocks.contains_key(name) || name.is_empty() {
                    return Err(format!("template: block `{name}` named twice or empty"));
                }
                current = Some((name.to_owned(), at + line.len()));
            }
            at += line.len();
        }
        if let Some((prev, start)) = current {
            blocks.insert(prev, text[start..].to_owned());
        }
        let template = Template { blocks };
        for (name, text) in &template.blocks {
            pieces(text).map_err(|e| format!("template block `{name}`: {e}"))?;
        }
        Ok(template)
    }

    fn text(&self, name: &str) -> Result<&str, String> {
        self.blocks
            .get(name)
            .map(String::as_str)
            .ok_or_else(|| format!("the template has no block `{name}`"))
    }

    /// The block `name` with its placeholders replaced by `values`, each used, none missing.
    pub(super) fn block(&self, name: &str, values: &[(&str, String)]) -> Result<String, String> {
        fill(self.text(name)?, values).map_err(|e| format!("template block `{name}`: {e}"))
    }

    /// The one-line block `name`, filled, without its line break: a phrase used inside a
    /// value of another block.
    pub(super) fn phrase(&self, name: &str, values: &[(&str, String)]) -> Result<String, String> {
        let text = self.block(name, values)?;
        match text.strip_suffix('\n') {
            Some(line) if !line.contains('\n') => Ok(line.to_owned()),
            _ => Err(format!("template block `{name}` is not one line")),
        }
    }

    /// The pieces of the block `name`, for reading a report back (the tests).
    #[cfg(test)]
    pub(super) fn pieces(&self, name: &str) -> Result<Vec<Piece<'_>>, String> {
        pieces(self.text(name)?)
    }
}

/// `text` as literal text and placeholders `{name}` (`name` of `a-z`, `0-9`, `_`).
fn pieces(text: &str) -> Result<Vec<Piece<'_>>, String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find(['{', '}']) {
        if rest[open..].starts_with('}') {
            return Err(format!("a `}}` without its `{{`: {:?}", &rest[..=open]));
        }
        let close = rest[open..]
            .find('}')
            .map(|c| open + c)
            .ok_or_else(|| format!("a `{{` without its `}}`: {:?}", &rest[open..]))?;
        let name = &rest[open + 1..close];
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        {
            return Err(format!("not a placeholder: {{{name}}}"));
        }
        if open > 0 {
            out.push(Piece::Text(&rest[..open]));
        }
        out.push(Piece::Slot(name));
        rest = &rest[close + 1..];
    }
    if !rest.is_empty() {
        out.push(Piece::Text(rest));
    }
    Ok(out)
}

/// `text` with every placeholder replaced by its value in `values`.
fn fill(text: &str, values: &[(&str, String)]) -> Result<String, String> {
    let mut used = vec![false; values.len()];
    let mut out = String::with_capacity(text.len());
    for piece in pieces(text)? {
        match piece {
            Piece::Text(t) => out.push_str(t),
            Piece::Slot(name) => {
                let i = values
                    .iter()
                    .position(|(n, _)| *n == name)
                    .ok_or_else(|| format!("no value for {{{name}}}"))?;
                used[i] = true;
                out.push_str(&values[i].1);
            }
        }
    }
    match values.iter().zip(&used).find(|(_, u)| !**u) {
        Some(((name, _), _)) => Err(format!("a value for {{{name}}}, which it does not use")),
        None => Ok(out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str =
        "preamble {ignored}\n<!-- block: a -->\nx = {x} m\n\n<!-- block: p -->\n{y} s\n";

    #[test]
    fn blocks_and_phrases_are_filled() {
        let t = Template::parse(TEXT).unwrap();
        assert_eq!(
            t.block("a", &[("x", "1.5".into())]).unwrap(),
            "x = 1.5 m\n\n"
        );
        assert_eq!(t.phrase("p", &[("y", "2".into())]).unwrap(), "2 s");
        assert!(t.phrase("a", &[("x", "1".into())]).is_err(), "two lines");
    }

    #[test]
    fn missing_unused_and_malformed_placeholders_are_refused() {
        let t = Template::parse(TEXT).unwrap();
        assert!(t.block("a", &[]).unwrap_err().contains("no value for {x}"));
        let e = t
            .block("a", &[("x", "1".into()), ("z", "2".into())])
            .unwrap_err();
        assert!(e.contains("{z}"), "{e}");
        assert!(t.block("b", &[]).unwrap_err().contains("no block `b`"));
        for bad in ["{X}", "{}", "a } b", "{open", "{a b}"] {
            let text = format!("<!-- block: a -->\n{bad}\n");
            assert!(Template::parse(&text).is_err(), "{bad}");
        }
        assert!(Template::parse("<!-- block: a -->\n<!-- block: a -->\n").is_err());
    }
}
