//! `documentation/index.html` of an FMU: the crate README (a small Markdown subset) and a table
//! of the variables, in one self-contained page with no date in it (reproducible bytes).

use model_description::{
    Causality, ModelInfo, VarType,
    write::{causality_name, format_f64, variability_name},
};

/// Escapes text for HTML element content and double- or single-quoted attributes.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

const STYLE: &str = "body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;\
line-height:1.4}table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #bbb;\
padding:.2em .5em;text-align:left;vertical-align:top}th{background:#eee}code,pre{background:\
#f4f4f4}pre{padding:.5em;overflow-x:auto}";

/// The whole page. `readme` is the crate's README in Markdown, if it exists.
pub(crate) fn page(info: &ModelInfo, readme: Option<&str>) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!("<title>{}</title>\n", escape(info.model_name)));
    h.push_str(&format!("<style>{STYLE}</style>\n</head>\n<body>\n"));
    match readme {
        Some(md) => h.push_str(&markdown(md)),
        None => {
            h.push_str(&format!("<h1>{}</h1>\n", escape(info.model_name)));
            h.push_str(&format!("<p>{}</p>\n", escape(info.description)));
        }
    }

    let e = &info.default_experiment;
    h.push_str("<h2>FMU</h2>\n<table>\n");
    for (key, value) in [
        ("FMI version", "2.0, Co-Simulation".to_owned()),
        ("modelName", info.model_name.to_owned()),
        ("modelIdentifier", info.model_identifier.to_owned()),
        ("GUID", info.guid.to_owned()),
        ("version", info.version.to_owned()),
        (
            "default experiment",
            format!(
                "start {} s, stop {} s, step {} s",
                format_f64(e.start_time),
                format_f64(e.stop_time),
                format_f64(e.step_size)
            ),
        ),
    ] {
        h.push_str(&format!(
            "<tr><th>{key}</th><td>{}</td></tr>\n",
            escape(&value)
        ));
    }
    h.push_str("</table>\n");

    h.push_str("<h2>Variables (as in modelDescription.xml)</h2>\n<table>\n");
    h.push_str("<tr><th>name</th><th>causality</th>");
    h.push_str("<th>variability</th><th>unit</th><th>start</th><th>min</th><th>max</th>");
    h.push_str("<th>description</th></tr>\n");
    for v in info.variables {
        let (unit, start, min, max) = match v.ty {
            VarType::Real {
                start,
                unit,
                display_unit,
                min,
                max,
            } => (
                match (unit, display_unit) {
                    (Some(u), Some(d)) => format!("{u} (shown in {d})"),
                    (Some(u), None) => u.to_owned(),
                    (None, _) => String::new(),
                },
                start.map(format_f64),
                min.map(format_f64),
                max.map(format_f64),
            ),
            VarType::Integer { start, min, max } => (
                String::new(),
                start.map(|x| x.to_string()),
                min.map(|x| x.to_string()),
                max.map(|x| x.to_string()),
            ),
            VarType::Boolean { start } => (String::new(), start.map(|b| b.to_string()), None, None),
            VarType::Enumeration {
                declared_type,
                start,
            } => {
                let item = |value: i32| {
                    let name = info
                        .enum_type(declared_type)
                        .and_then(|t| t.items.iter().find(|i| i.value == value))
                        .map_or("?", |i| i.name);
                    format!("{value} ({name})")
                };
                (
                    format!("enumeration {declared_type}"),
                    start.map(item),
                    None,
                    None,
                )
            }
        };
        let cells = [
            v.name.to_owned(),
            causality_name(v.causality).to_owned(),
            variability_name(v.variability).to_owned(),
            unit,
            start.unwrap_or_default(),
            min.unwrap_or_default(),
            max.unwrap_or_default(),
            v.description.to_owned(),
        ];
        h.push_str("<tr>");
        for (i, cell) in cells.iter().enumerate() {
            if i == 0 {
                h.push_str(&format!("<td><code>{}</code></td>", escape(cell)));
            } else {
                h.push_str(&format!("<td>{}</td>", escape(cell)));
            }
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
    let outputs = info
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .count();
    h.push_str(&format!(
        "<p>{} variables, {outputs} outputs. Generated by <code>cargo xtask fmu</code> from the \
         <code>model-description</code> tables.</p>\n",
        info.variables.len()
    ));

    for ty in info.enum_types {
        h.push_str(&format!(
            "<h3>Enumeration <code>{}</code></h3>\n<p>{}</p>\n<table>\n",
            escape(ty.name),
            escape(ty.description)
        ));
        h.push_str("<tr><th>value</th><th>name</th><th>description</th></tr>\n");
        for item in ty.items {
            h.push_str(&format!(
                "<tr><td>{}</td><td><code>{}</code></td><td>{}</td></tr>\n",
                item.value,
                escape(item.name),
                escape(item.description)
            ));
        }
        h.push_str("</table>\n");
    }
    h.push_str("</body>\n</html>\n");
    h
}

/// Renders the Markdown a README needs: ATX headings, paragraphs, `-`/`*`/`1.` lists, fenced
/// code blocks, pipe tables, and inline `code` and **bold**. Anything else stays literal text;
/// everything is escaped.
pub(crate) fn markdown(md: &str) -> String {
    #[derive(PartialEq)]
    enum Block {
        None,
        Paragraph,
        List(&'static str),
        Table,
    }
    fn close(out: &mut String, block: &mut Block) {
        match block {
            Block::None => {}
            Block::Paragraph => out.push_str("</p>\n"),
            Block::List(tag) => out.push_str(&format!("</li>\n</{tag}>\n")),
            Block::Table => out.push_str("</table>\n"),
        }
        *block = Block::None;
    }

    let mut out = String::new();
    let mut block = Block::None;
    let mut lines = md.lines();
    while let Some(line) = lines.next() {
        let trimmed = line.trim();
        if trimmed.starts_with("```") {
            close(&mut out, &mut block);
            out.push_str("<pre><code>");
            for code in lines.by_ref() {
                if code.trim_start().starts_with("```") {
                    break;
                }
                out.push_str(&escape(code));
                out.push('\n');
            }
            out.push_str("</code></pre>\n");
            continue;
        }
        if trimmed.is_empty() {
            close(&mut out, &mut block);
            continue;
        }
        let hashes = trimmed.bytes().take_while(|&b| b == b'#').count();
        if (1..=6).contains(&hashes) && trimmed[hashes..].starts_with(' ') {
            close(&mut out, &mut block);
            let text = inline(trimmed[hashes..].trim());
            out.push_str(&format!("<h{hashes}>{text}</h{hashes}>\n"));
            continue;
        }
        if trimmed.starts_with('|') {
            let cells: Vec<&str> = trimmed
                .trim_matches('|')
                .split('|')
                .map(str::trim)
                .collect();
            if cells
                .iter()
                .all(|c| !c.is_empty() && c.chars().all(|ch| "-: ".contains(ch)))
            {
                continue; // the header separator row
            }
            let header = block != Block::Table;
            if header {
                close(&mut out, &mut block);
                out.push_str("<table>\n");
                block = Block::Table;
            }
            let tag = if header { "th" } else { "td" };
            out.push_str("<tr>");
            for cell in cells {
                out.push_str(&format!("<{tag}>{}</{tag}>", inline(cell)));
            }
            out.push_str("</tr>\n");
            continue;
        }
        let item = list_item(trimmed);
        let indented = line.starts_with([' ', '\t']);
        match (item, &block) {
            (Some((tag, text)), Block::List(open)) if *open == tag => {
                out.push_str(&format!("</li>\n<li>{}", inline(text)));
            }
            (Some((tag, text)), _) => {
                close(&mut out, &mut block);
                out.push_str(&format!("<{tag}>\n<li>{}", inline(text)));
                block = Block::List(tag);
            }
            (None, Block::List(_) | Block::Paragraph) if indented || block == Block::Paragraph => {
                out.push('\n');
                out.push_str(&inline(trimmed));
            }
            (None, _) => {
                close(&mut out, &mut block);
                out.push_str(&format!("<p>{}", inline(trimmed)));
                block = Block::Paragraph;
            }
        }
    }
    close(&mut out, &mut block);
    out
}

/// `Some((list tag, text))` for a list item line.
fn list_item(line: &str) -> Option<(&'static str, &str)> {
    if let Some(text) = line.strip_prefix("- ").or_else(|| line.strip_prefix("* ")) {
        return Some(("ul", text));
    }
    let digits = line.bytes().take_while(u8::is_ascii_digit).count();
    let text = line[digits..].strip_prefix(". ")?;
    (digits > 0).then_some(("ol", text))
}

/// Inline markup: `code` spans (taken literally) and **bold**; the rest escaped.
fn inline(text: &str) -> String {
    let mut out = String::new();
    for (i, part) in text.split('`').enumerate() {
        if i % 2 == 1 {
            out.push_str(&format!("<code>{}</code>", escape(part)));
        } else {
            for (j, piece) in part.split("**").enumerate() {
                if j % 2 == 1 {
                    out.push_str(&format!("<strong>{}</strong>", emphasis(piece)));
                } else {
                    out.push_str(&emphasis(piece));
                }
            }
        }
    }
    out
}

/// `*emphasis*` (a `*` before a non-space, closed by a `*` after one; `a * b` stays); the rest
/// escaped.
fn emphasis(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(open) = rest.find('*') {
        let after = &rest[open + 1..];
        let close = after
            .find('*')
            .filter(|&c| c > 0 && !after.starts_with(' ') && !after[..c].ends_with(' '));
        let Some(close) = close else {
            out.push_str(&escape(&rest[..=open]));
            rest = after;
            continue;
        };
        out.push_str(&escape(&rest[..open]));
        out.push_str(&format!("<em>{}</em>", escape(&after[..close])));
        rest = &after[close + 1..];
    }
    out.push_str(&escape(rest));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_everything_special() {
        assert_eq!(
            escape(r#"a<b>&"c"'d'"#),
            "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;"
        );
        assert_eq!(escape("θ₁ in rad"), "θ₁ in rad");
    }

    #[test]
    fn markdown_subset_is_escaped() {
        let md = "# Plant <FMU>\n\nTorque `tau < 1` and **x & y**\n*continued* a * b.\n\n- one\n- two\n\n\
                  | a | b |\n|---|---|\n| <1> | 2 |\n\n```\nM(q) <- q\n```\n";
        let html = markdown(md);
        assert_eq!(
            html,
            "<h1>Plant &lt;FMU&gt;</h1>\n\
             <p>Torque <code>tau &lt; 1</code> and <strong>x &amp; y</strong>\n<em>continued</em> a * b.</p>\n\
             <ul>\n<li>one</li>\n<li>two</li>\n</ul>\n\
             <table>\n<tr><th>a</th><th>b</th></tr>\n<tr><td>&lt;1&gt;</td><td>2</td></tr>\n\
             </table>\n<pre><code>M(q) &lt;- q\n</code></pre>\n"
        );
    }

    #[test]
    fn page_lists_every_variable() {
        let info = &model_description::plant::PLANT;
        let page = page(info, None);
        for v in info.variables {
            assert!(page.contains(&format!("<td><code>{}</code></td>", escape(v.name))));
        }
        assert!(page.contains(&escape(info.description)));
        assert!(!page.contains("<script"));
    }
}
