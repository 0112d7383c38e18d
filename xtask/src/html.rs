//! `documentation/index.html` of an FMU: the crate README (CommonMark with GFM tables, rendered
//! by pulldown-cmark) and a table of the variables, in one self-contained page with no date in
//! it (reproducible bytes).

use pulldown_cmark::{Event, Options, Parser, Tag, TagEnd};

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
                min_exclusive,
            } => (
                match (unit, display_unit) {
                    (Some(u), Some(d)) => format!("{u} (shown in {d})"),
                    (Some(u), None) => u.to_owned(),
                    (None, _) => String::new(),
                },
                start.map(format_f64),
                // A strict bound is shown as "> min".
                min.map(|m| match min_exclusive {
                    true => format!("> {}", format_f64(m)),
                    false => format_f64(m),
                }),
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

/// Renders a README's CommonMark with GFM tables (pulldown-cmark) so that the page stays
/// self-contained and inert: raw HTML is shown as text (escaped), images as their alt text, and
/// links only when they are absolute (`http:`, `https:`, `mailto:`): a relative link (another
/// file of the repository, not in the archive) or an anchor becomes its plain text.
pub(crate) fn markdown(md: &str) -> String {
    // For each open link or image: whether its start tag was kept (so is its end tag).
    let mut kept = Vec::new();
    let events = Parser::new_ext(md, Options::ENABLE_TABLES).filter_map(|event| match event {
        Event::Html(raw) | Event::InlineHtml(raw) => Some(Event::Text(raw)),
        Event::Start(Tag::Link { ref dest_url, .. }) => {
            let absolute = ["http://", "https://", "mailto:"]
                .iter()
                .any(|scheme| dest_url.starts_with(scheme));
            kept.push(absolute);
            absolute.then_some(event)
        }
        Event::Start(Tag::Image { .. }) => {
            kept.push(false);
            None
        }
        Event::End(TagEnd::Link | TagEnd::Image) => kept.pop().unwrap_or(false).then_some(event),
        event => Some(event),
    });
    let mut out = String::new();
    pulldown_cmark::html::push_html(&mut out, events);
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
    fn markdown_is_rendered_and_escaped() {
        let md = "# Plant <FMU>\n\nTorque `tau < 1` and **x & y**\n*continued* a * b.\n\n- one\n- two\n\n\
                  | a | b |\n|---|---|\n| <1> | `2` |\n\n```\nM(q) <- q\n```\n";
        let html = markdown(md);
        assert_eq!(
            html,
            "<h1>Plant &lt;FMU&gt;</h1>\n\
             <p>Torque <code>tau &lt; 1</code> and <strong>x &amp; y</strong>\n<em>continued</em> a * b.</p>\n\
             <ul>\n<li>one</li>\n<li>two</li>\n</ul>\n\
             <table><thead><tr><th>a</th><th>b</th></tr></thead><tbody>\n\
             <tr><td>&lt;1&gt;</td><td><code>2</code></td></tr>\n</tbody></table>\n\
             <pre><code>M(q) &lt;- q\n</code></pre>\n"
        );
    }

    #[test]
    fn markdown_stays_self_contained_and_inert() {
        let md = "See [the notes](../docs/notes.md), [a section](#x) and \
                  [the spec](https://fmi-standard.org/).\n\n![plot](https://example.org/p.png)\n\n\
                  <script>alert(1)</script>\n\nA <b>bold</b> tag.\n";
        let html = markdown(md);
        assert_eq!(
            html,
            "<p>See the notes, a section and \
             <a href=\"https://fmi-standard.org/\">the spec</a>.</p>\n\
             <p>plot</p>\n\
             &lt;script&gt;alert(1)&lt;/script&gt;\n\
             <p>A &lt;b&gt;bold&lt;/b&gt; tag.</p>\n"
        );
    }

    #[test]
    fn readmes_render_with_their_tables() {
        for fmu in crate::fmu::FMUS {
            let md = std::fs::read_to_string(crate::project_root().join(fmu.readme())).unwrap();
            let page = page(fmu.info, Some(&md));
            let tables = md.lines().filter(|l| l.starts_with("|---")).count();
            assert!(tables > 0, "{}", fmu.readme());
            // The README's tables, then the FMU, the variable and the enumeration tables.
            let ours = 2 + fmu.info.enum_types.len();
            assert_eq!(
                page.matches("<table>").count(),
                tables + ours,
                "{}",
                fmu.readme()
            );
            assert_eq!(page.matches("<h1>").count(), 1, "{}", fmu.readme());
            assert!(!page.contains("<script") && !page.contains("href=\"../"));
            assert!(page.contains(&format!("<title>{}</title>", escape(fmu.info.model_name))));
        }
    }

    #[test]
    fn page_lists_every_variable() {
        let info = &fmu_registry::plant::PLANT;
        let page = page(info, None);
        for v in info.variables {
            assert!(page.contains(&format!("<td><code>{}</code></td>", escape(v.name))));
        }
        assert!(page.contains(&escape(info.description)));
        assert!(!page.contains("<script"));
    }
}
