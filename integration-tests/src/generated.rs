//! Blocks of the documentation that a test renders: between `<!-- NAME:begin -->` and
//! `<!-- NAME:end -->` in a Markdown file of the workspace. A test renders the block from what
//! it measured and calls [`check_block`]: the file must hold exactly that, or, with the
//! environment variable `UPDATE_README=1`, is rewritten to hold it.

use std::fs;

use crate::archive::workspace_root;

/// `text` with the block `name` replaced by `content`, or why not.
pub fn with_block(text: &str, name: &str, content: &str) -> Result<String, String> {
    let (begin, end) = (
        format!("<!-- {name}:begin -->"),
        format!("<!-- {name}:end -->"),
    );
    xtask::replace_block(text, &begin, &begin, &end, content)
}

/// Checks that the block `name` of the workspace file `file` (e.g. `docs/reliability.md`) is `content`
/// (a Markdown fragment ending in a newline); rewrites it if `UPDATE_README=1`. `test` is the
/// command that renders it, for the message.
pub fn check_block(file: &str, name: &str, content: &str, test: &str) {
    let path = workspace_root().join(file);
    let text = fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .replace("\r\n", "\n");
    let new = with_block(&text, name, content).unwrap_or_else(|e| panic!("{file}: {e}"));
    if new == text {
        return;
    }
    if std::env::var("UPDATE_README").is_ok_and(|v| v == "1") {
        fs::write(&path, new).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        eprintln!("updated the block {name} of {}", path.display());
        return;
    }
    panic!(
        "the block {name} of {file} is not the one the test renders; regenerate it with\n    \
         UPDATE_README=1 {test}"
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_block_is_replaced_between_its_markers() {
        let text = "a\n<!-- t:begin -->\nold\n<!-- t:end -->\nb\n";
        assert_eq!(
            with_block(text, "t", "new\n").unwrap(),
            "a\n<!-- t:begin -->\nnew\n<!-- t:end -->\nb\n"
        );
        assert!(with_block(text, "u", "x").is_err());
        assert!(with_block("<!-- t:end --><!-- t:begin -->", "t", "x").is_err());
    }
}
