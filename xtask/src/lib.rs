//! The pieces of `cargo xtask` that tests outside it use too, so that each has one home.
//!
//! - [`Slugs`] and [`github_slug`]: the `id`s GitHub gives the headings of a Markdown file.
//!   The archives' documentation pages and the release bundle's HTML (`xtask/src/html.rs`)
//!   give their headings these ids, so that `#anchor` links resolve there as on GitHub; the
//!   link check `integration-tests/tests/referenced_paths.rs` resolves the `#fragment` of
//!   the repository's Markdown links with them.
//! - [`replace_block`]: a generated block of a tracked file, between its begin and end
//!   markers; the writers of `cargo xtask paper`, `bench --write-docs` and `--layer-checks`,
//!   the documentation blocks the integration tests render (`integration-tests/src/generated.rs`)
//!   and the registry's generated lists (`fmu-registry/tests/generated.rs`) all use it.

use std::collections::BTreeMap;

/// GitHub's id of a heading whose rendered text is `text` (code spans, emphasis and link
/// targets already dropped): the text in lower case, without the characters that are neither
/// letters, digits, `_`, `-` nor spaces, spaces as `-`. Blanks around `text` are kept (as
/// `-`): trim it first where the text can have them.
pub fn github_slug(text: &str) -> String {
    text.to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The `id`s GitHub gives the headings of one Markdown file, in order: each [`github_slug`];
/// the second heading with the same id gets `-1` appended, the third `-2`, and so on.
#[derive(Debug, Default)]
pub struct Slugs {
    seen: BTreeMap<String, usize>,
}

impl Slugs {
    /// The id of the next heading, whose rendered text is `text`.
    pub fn slug(&mut self, text: &str) -> String {
        let base = github_slug(text);
        let mut slug = base.clone();
        while let Some(n) = self.seen.get_mut(&slug) {
            *n += 1;
            slug = format!("{base}-{n}");
        }
        self.seen.insert(slug.clone(), 0);
        slug
    }
}

/// `text` with its generated block replaced by `body` (whole lines, each ending in a newline):
/// the block starts at the marker that begins with `begin`, which is rewritten as
/// `begin_line` (the same text, or `begin` followed by a note such as how to regenerate it),
/// and ends at the first `end` after it, which is kept. An error says what is missing or
/// ambiguous: no begin marker, no end marker after it, or a second begin marker after the
/// block.
pub fn replace_block(
    text: &str,
    begin: &str,
    begin_line: &str,
    end: &str,
    body: &str,
) -> Result<String, String> {
    let b = text
        .find(begin)
        .ok_or_else(|| format!("no {begin} marker"))?;
    let e = text[b..]
        .find(end)
        .map(|e| b + e)
        .ok_or_else(|| format!("no {end} marker after {begin}"))?;
    if text[e + end.len()..].contains(begin) {
        return Err(format!("two {begin} markers"));
    }
    Ok(format!("{}{begin_line}\n{body}{}", &text[..b], &text[e..]))
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_block_is_replaced_between_its_markers() {
        let text = "a\n<!-- t:begin -->\nold\n<!-- t:end -->\nb\n";
        let m = (
            "<!-- t:begin",
            "<!-- t:begin (generated) -->",
            "<!-- t:end -->",
        );
        assert_eq!(
            replace_block(text, m.0, m.1, m.2, "new\n").unwrap(),
            "a\n<!-- t:begin (generated) -->\nnew\n<!-- t:end -->\nb\n"
        );
        assert!(replace_block("a\n", m.0, m.1, m.2, "").is_err());
        assert!(replace_block("<!-- t:end --><!-- t:begin -->", m.0, m.1, m.2, "").is_err());
        assert!(replace_block(&format!("{text}{text}"), m.0, m.1, m.2, "").is_err());
    }

    use super::*;

    /// Ids as GitHub makes them: lower case, punctuation dropped but `-` and `_`, blanks to
    /// `-`, letters of any script kept; repeats numbered from 1.
    #[test]
    fn slugs_are_githubs() {
        assert_eq!(
            github_slug("FMI 2.0 behaviour (all three FMUs)"),
            "fmi-20-behaviour-all-three-fmus"
        );
        assert_eq!(
            github_slug("--set: parameters and units"),
            "--set-parameters-and-units"
        );
        assert_eq!(github_slug("θ1 against eq. 43"), "θ1-against-eq-43");
        assert_eq!(github_slug("master_algorithm"), "master_algorithm");
        let mut slugs = Slugs::default();
        let ids: Vec<String> = ["Usage", "Usage", "Other", "Usage"]
            .iter()
            .map(|t| slugs.slug(t))
            .collect();
        assert_eq!(ids, ["usage", "usage-1", "other", "usage-2"]);
    }
}
