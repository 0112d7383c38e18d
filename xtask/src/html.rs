//! HTML pages rendered from the project's Markdown (CommonMark with GFM tables, by
//! pulldown-cmark), with no date in them (reproducible bytes):
//!
//! - [`page`]: an FMU's `documentation/index.html`: the FMU folder's README, a table of the FMU
//!   and one of its variables, between a header and a footer naming the project, its version
//!   and its repository;
//! - [`document`]: one Markdown file of the release bundle (`cargo xtask dist`).
//!
//! Links ([`Links`]): `http:`, `https:` and `mailto:` links are kept, other schemes become
//! their text; `#anchor` links are kept, and every heading gets the `id` GitHub gives it
//! ([`Slugs`]), so that they resolve on the page as they do on GitHub. A relative link (or
//! image) is resolved against the Markdown file's folder in the repository: to a file of the
//! output (the bundle) it becomes a relative link to that file, to anything else the absolute
//! URL of the file in the repository at the release tag, `<repository>/blob/v<version>/<path>`
//! (`tree/` for a folder, `raw/` for an image). A link that leaves the repository is an error.
//! Raw HTML is shown as text (escaped) and HTML comments are dropped: the pages are inert.

use pulldown_cmark::{CowStr, Event, LinkType, Options, Parser, Tag, TagEnd};

// The heading ids GitHub gives ([`Slugs`]): the xtask's library, which the link check of
// `integration-tests/tests/referenced_paths.rs` uses too.
use xtask::Slugs;

use model_description::{
    Causality, ModelInfo, VarType,
    write::{causality_name, format_f64, variability_name},
};

/// The project's name.
pub(crate) const PROJECT: &str = "scara-fmu";
/// The project's version: the workspace's (`[workspace.package] version`), which every FMU's
/// `version` attribute also is.
pub(crate) const VERSION: &str = env!("CARGO_PKG_VERSION");
/// The project's URL: the workspace's `[workspace.package] repository`.
pub(crate) const REPOSITORY: &str = env!("CARGO_PKG_REPOSITORY");
/// The workspace's licence expression.
pub(crate) const LICENSE: &str = env!("CARGO_PKG_LICENSE");

/// The URL of `path` (a repository path, '/'-separated) in the repository at the release tag
/// `v<version>`: `blob/` for a file, `tree/` for a folder, `raw/` for an image to show.
pub(crate) fn repository_url(path: &str, image: bool) -> String {
    let kind = if image {
        "raw"
    } else if path.is_empty() || path.ends_with('/') || crate::project_root().join(path).is_dir() {
        "tree"
    } else {
        "blob"
    };
    format!("{REPOSITORY}/{kind}/v{VERSION}/{path}")
}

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
#f4f4f4}pre{padding:.5em;overflow-x:auto}img{max-width:100%}header,footer{color:#555;\
font-size:.9em}header{border-bottom:1px solid #ddd}footer{border-top:1px solid #ddd;\
margin-top:2em}";

/// How the links of one Markdown file resolve.
pub(crate) struct Links<'a> {
    /// The file's path in the repository ('/'-separated), against whose folder relative links
    /// resolve.
    pub(crate) source: &'a str,
    /// For a repository path (a file or folder), the link to it relative to the page when the
    /// output has it; `None`: not in the output (the link goes to the repository).
    pub(crate) local: &'a dyn Fn(&str) -> Option<String>,
}

impl Links<'_> {
    /// An FMU archive: nothing of the repository is in it.
    pub(crate) fn archive(source: &str) -> Links<'_> {
        Links {
            source,
            local: &|_| None,
        }
    }

    /// The URL a link or image destination becomes: `None` for a scheme other than `http`,
    /// `https` and `mailto` (the link is dropped, its text kept).
    fn resolve(&self, dest: &str, image: bool) -> Result<Option<String>, String> {
        if dest.starts_with('#') {
            return Ok(Some(dest.to_owned()));
        }
        if let Some(scheme) = scheme(dest) {
            let kept = ["http", "https", "mailto"]
                .iter()
                .any(|s| scheme.eq_ignore_ascii_case(s));
            return Ok(kept.then(|| dest.to_owned()));
        }
        let split = dest.find(['#', '?']).unwrap_or(dest.len());
        let (path, suffix) = dest.split_at(split);
        let path = repository_path(self.source, path)
            .ok_or_else(|| format!("{}: the link `{dest}` leaves the repository", self.source))?;
        Ok(Some(match (self.local)(&path) {
            Some(href) => format!("{href}{suffix}"),
            None => format!("{}{suffix}", repository_url(&path, image)),
        }))
    }
}

/// The scheme of an absolute URL (`https` of `https://x`), `None` for a relative reference.
fn scheme(url: &str) -> Option<&str> {
    let colon = url.find(':')?;
    let scheme = &url[..colon];
    let mut chars = scheme.chars();
    let valid = chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c));
    valid.then_some(scheme)
}

/// The repository path a relative link `path` of the file `source` points at: resolved
/// against `source`'s folder (against the root when it starts with `/`), `.` and `..` applied,
/// a trailing `/` kept. `None` when it leaves the repository.
pub(crate) fn repository_path(source: &str, path: &str) -> Option<String> {
    let mut parts: Vec<&str> = if path.starts_with('/') {
        Vec::new()
    } else {
        let mut dir: Vec<&str> = source.split('/').collect();
        dir.pop();
        dir
    };
    for part in path.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop()?;
            }
            part => parts.push(part),
        }
    }
    let mut joined = parts.join("/");
    if path.ends_with('/') && !joined.is_empty() {
        joined.push('/');
    }
    Some(joined)
}

/// Renders Markdown to HTML with the links resolved by `links` and the headings' `id`s from
/// `slugs` (see the module comment).
pub(crate) fn markdown(md: &str, links: &Links, slugs: &mut Slugs) -> Result<String, String> {
    let mut events: Vec<Event> = Vec::new();
    // For each open link or image: whether its start tag was kept (so is its end tag).
    let mut kept = Vec::new();
    // The open heading: the index of its start tag in `events` and its text so far.
    let mut heading: Option<(usize, String)> = None;
    let mut in_comment = false;
    for event in Parser::new_ext(md, Options::ENABLE_TABLES) {
        if let (Some((_, text)), Event::Text(t) | Event::Code(t)) = (&mut heading, &event) {
            text.push_str(t);
        }
        match event {
            Event::Html(raw) | Event::InlineHtml(raw) => {
                if raw.trim_start().starts_with("<!--") {
                    in_comment = true;
                }
                if in_comment {
                    in_comment = !raw.contains("-->");
                    continue;
                }
                events.push(Event::Text(raw));
            }
            Event::Start(Tag::Link {
                link_type,
                dest_url,
                title,
                id,
            }) => {
                let url = match link_type {
                    LinkType::Email => Some(dest_url.to_string()),
                    _ => links.resolve(&dest_url, false)?,
                };
                kept.push(url.is_some());
                if let Some(url) = url {
                    events.push(Event::Start(Tag::Link {
                        link_type,
                        dest_url: CowStr::from(url),
                        title,
                        id,
                    }));
                }
            }
            Event::Start(Tag::Image {
                link_type,
                dest_url,
                title,
                id,
            }) => {
                let url = links.resolve(&dest_url, true)?;
                kept.push(url.is_some());
                if let Some(url) = url {
                    events.push(Event::Start(Tag::Image {
                        link_type,
                        dest_url: CowStr::from(url),
                        title,
                        id,
                    }));
                }
            }
            Event::End(TagEnd::Link | TagEnd::Image) => {
                if kept.pop().unwrap_or(false) {
                    events.push(event);
                }
            }
            Event::Start(Tag::Heading { .. }) => {
                heading = Some((events.len(), String::new()));
                events.push(event);
            }
            Event::End(TagEnd::Heading(_)) => {
                if let Some((start, text)) = heading.take()
                    && let Event::Start(Tag::Heading { id, .. }) = &mut events[start]
                    && id.is_none()
                {
                    *id = Some(CowStr::from(slugs.slug(&text)));
                }
                events.push(event);
            }
            event => events.push(event),
        }
    }
    let mut out = String::new();
    pulldown_cmark::html::push_html(&mut out, events.into_iter());
    Ok(out)
}

/// `<h2 id="…">text</h2>`, the id from `slugs`.
fn h2(slugs: &mut Slugs, text: &str, html: &str) -> String {
    format!("<h2 id=\"{}\">{html}</h2>\n", escape(&slugs.slug(text)))
}

/// The HTML document around `body`: `title`, the style, `header` and `footer`.
fn shell(title: &str, header: &str, body: &str, footer: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <header>{header}</header>\n<main>\n{body}</main>\n<footer>{footer}</footer>\n\
         </body>\n</html>\n",
        escape(title)
    )
}

/// `<a href="url">text</a>`, both escaped.
fn anchor(url: &str, text: &str) -> String {
    format!("<a href=\"{}\">{}</a>", escape(url), escape(text))
}

/// The line naming the project: `scara-fmu 0.1.0 · <repository>`, linked.
fn project_line() -> String {
    format!(
        "{} {VERSION} · {}",
        anchor(REPOSITORY, PROJECT),
        anchor(REPOSITORY, REPOSITORY)
    )
}

/// One Markdown file of the release bundle as a page: `nav` (HTML) in the header.
pub(crate) fn document(md: &str, links: &Links, nav: &str) -> Result<String, String> {
    let mut slugs = Slugs::default();
    let body = markdown(md, links, &mut slugs)?;
    let title = Parser::new(md)
        .skip_while(|e| !matches!(e, Event::Start(Tag::Heading { .. })))
        .take_while(|e| !matches!(e, Event::End(TagEnd::Heading(_))))
        .filter_map(|e| match e {
            Event::Text(t) | Event::Code(t) => Some(t.to_string()),
            _ => None,
        })
        .collect::<String>();
    let title = if title.is_empty() {
        links.source.to_owned()
    } else {
        title
    };
    let header = format!("<p>{} · {nav}</p>", project_line());
    let footer = format!(
        "<p>{} {VERSION}, licensed {}. This page: {} rendered.</p>",
        escape(PROJECT),
        escape(LICENSE),
        anchor(&repository_url(links.source, false), links.source)
    );
    Ok(shell(&title, &header, &body, &footer))
}

/// An FMU's `documentation/index.html`: `readme` (the FMU folder's README, at the repository
/// path `readme_path`) rendered, then the FMU and its variables. The FMU's `version` must be
/// the project's (the page names both).
pub(crate) fn page(info: &ModelInfo, readme: Option<(&str, &str)>) -> Result<String, String> {
    if info.version != VERSION {
        return Err(format!(
            "{}: version {} is not the workspace's {VERSION}",
            info.model_identifier, info.version
        ));
    }
    let mut slugs = Slugs::default();
    let mut h = String::new();
    match readme {
        Some((path, md)) => h.push_str(&markdown(md, &Links::archive(path), &mut slugs)?),
        None => {
            h.push_str(&format!(
                "<h1 id=\"{}\">{}</h1>\n",
                escape(&slugs.slug(info.model_name)),
                escape(info.model_name)
            ));
            h.push_str(&format!("<p>{}</p>\n", escape(info.description)));
        }
    }

    let e = &info.default_experiment;
    h.push_str(&h2(&mut slugs, "FMU", "FMU"));
    h.push_str("<table>\n");
    h.push_str(&format!(
        "<tr><th>project</th><td>{} {VERSION} ({})</td></tr>\n",
        escape(PROJECT),
        anchor(REPOSITORY, REPOSITORY)
    ));
    for (key, value) in [
        (
            "FMI version",
            if info.model_exchange {
                "2.0, Model Exchange and Co-Simulation"
            } else {
                "2.0, Co-Simulation"
            }
            .to_owned(),
        ),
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

    h.push_str(&h2(
        &mut slugs,
        "Variables (as in modelDescription.xml)",
        "Variables (as in modelDescription.xml)",
    ));
    h.push_str("<table>\n");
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
            "<h3 id=\"{}\">Enumeration <code>{}</code></h3>\n<p>{}</p>\n<table>\n",
            escape(&slugs.slug(&format!("Enumeration {}", ty.name))),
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

    let header = format!(
        "<p>{} · <code>{}.fmu</code>, FMI 2.0 {}</p>",
        project_line(),
        escape(info.model_identifier),
        if info.model_exchange {
            "Model Exchange and Co-Simulation"
        } else {
            "Co-Simulation"
        }
    );
    let source = match readme {
        Some((path, _)) => format!(
            "{} and the model description",
            anchor(&repository_url(path, false), path)
        ),
        None => "the model description".to_owned(),
    };
    let footer = format!(
        "<p>{} {VERSION}, licensed {}. This page: {source}, rendered by <code>cargo xtask \
         fmu</code>.</p>",
        escape(PROJECT),
        escape(LICENSE)
    );
    Ok(shell(info.model_name, &header, &h, &footer))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn render(source: &str, md: &str) -> String {
        markdown(md, &Links::archive(source), &mut Slugs::default()).unwrap()
    }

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
        assert_eq!(
            render("plant-fmu/README.md", md),
            "<h1 id=\"plant-\">Plant &lt;FMU&gt;</h1>\n\
             <p>Torque <code>tau &lt; 1</code> and <strong>x &amp; y</strong>\n<em>continued</em> a * b.</p>\n\
             <ul>\n<li>one</li>\n<li>two</li>\n</ul>\n\
             <table><thead><tr><th>a</th><th>b</th></tr></thead><tbody>\n\
             <tr><td>&lt;1&gt;</td><td><code>2</code></td></tr>\n</tbody></table>\n\
             <pre><code>M(q) &lt;- q\n</code></pre>\n"
        );
    }

    /// In an archive, relative links go to the repository at the release tag (`tree/` for a
    /// folder, `raw/` for an image), anchors stay, other schemes become text, raw HTML is
    /// text and comments vanish.
    #[test]
    fn markdown_links_leave_nothing_dangling_and_stay_inert() {
        let md = "See [the notes](../docs/design/paper-notes.md#item-12), [a section](#x), \
                  [the folder](../docs/), [a file](src/lib.rs?plain=1), \
                  [the spec](https://fmi-standard.org/), [js](javascript:alert(1)) and \
                  <a@b.org>.\n\n![plot](../docs/figures/jacobi.png)\n\n\
                  <script>alert(1)</script>\n\n<!-- generated:begin -->\n\nA <b>bold</b> tag.\n";
        let v = format!("{REPOSITORY}/blob/v{VERSION}");
        assert_eq!(
            render("plant-fmu/README.md", md),
            format!(
                "<p>See <a href=\"{v}/docs/design/paper-notes.md#item-12\">the notes</a>, \
                 <a href=\"#x\">a section</a>, \
                 <a href=\"{REPOSITORY}/tree/v{VERSION}/docs/\">the folder</a>, \
                 <a href=\"{v}/plant-fmu/src/lib.rs?plain=1\">a file</a>, \
                 <a href=\"https://fmi-standard.org/\">the spec</a>, js and \
                 <a href=\"mailto:a@b.org\">a@b.org</a>.</p>\n\
                 <p><img src=\"{REPOSITORY}/raw/v{VERSION}/docs/figures/jacobi.png\" alt=\"plot\" /></p>\n\
                 &lt;script&gt;alert(1)&lt;/script&gt;\n\
                 <p>A &lt;b&gt;bold&lt;/b&gt; tag.</p>\n"
            )
        );
        let err = markdown(
            "[up](../../x.md)",
            &Links::archive("plant-fmu/README.md"),
            &mut Slugs::default(),
        )
        .unwrap_err();
        assert!(err.contains("`../../x.md` leaves the repository"), "{err}");
    }

    /// A file the output has is linked relatively, with the fragment kept.
    #[test]
    fn local_files_are_linked_relatively() {
        let local = |path: &str| (path == "docs/usage.md").then(|| "../docs/usage.html".to_owned());
        let links = Links {
            source: "plant-fmu/README.md",
            local: &local,
        };
        let html = markdown("[u](../docs/usage.md#cli)", &links, &mut Slugs::default()).unwrap();
        assert_eq!(html, "<p><a href=\"../docs/usage.html#cli\">u</a></p>\n");
    }

    #[test]
    fn repository_paths() {
        let p = |source, path| repository_path(source, path);
        assert_eq!(
            p("README.md", "docs/performance.md").as_deref(),
            Some("docs/performance.md")
        );
        assert_eq!(
            p("docs/design/README.md", "../performance.md").as_deref(),
            Some("docs/performance.md")
        );
        assert_eq!(
            p("docs/performance.md", "./../README.md").as_deref(),
            Some("README.md")
        );
        assert_eq!(
            p("docs/performance.md", "/python/").as_deref(),
            Some("python/")
        );
        assert_eq!(p("docs/performance.md", "../..").as_deref(), None);
    }

    /// The ids are GitHub's (github-slugger): punctuation dropped, `_` and `-` kept, repeats
    /// numbered from 1; the anchors the repository's Markdown uses on GitHub.
    #[test]
    fn heading_ids_are_githubs() {
        let mut slugs = Slugs::default();
        for (text, slug) in [
            (
                "The torques' time stamp `tau_time`",
                "the-torques-time-stamp-tau_time",
            ),
            (
                "Co-simulation masters: nothing to set (`master_algorithm`)",
                "co-simulation-masters-nothing-to-set-master_algorithm",
            ),
            (
                "FMI 2.0 behaviour (both FMUs)",
                "fmi-20-behaviour-both-fmus",
            ),
            (
                "Use in co-simulation engines",
                "use-in-co-simulation-engines",
            ),
            ("Variables", "variables"),
            ("Variables", "variables-1"),
            ("Variables", "variables-2"),
            ("θ₁ and ω", "θ₁-and-ω"),
        ] {
            assert_eq!(slugs.slug(text), slug, "{text}");
        }
        let html = render("a.md", "## How to connect\n\n### `x` → y\n");
        assert_eq!(
            html,
            "<h2 id=\"how-to-connect\">How to connect</h2>\n<h3 id=\"x--y\"><code>x</code> → y</h3>\n"
        );
    }

    #[test]
    fn readmes_render_with_their_tables() {
        for fmu in crate::fmu::FMUS {
            let md = std::fs::read_to_string(crate::project_root().join(fmu.readme())).unwrap();
            let page = page(fmu.info, Some((&fmu.readme(), &md))).unwrap();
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
            assert_eq!(page.matches("<h1 ").count(), 1, "{}", fmu.readme());
            assert!(!page.contains("<script") && !page.contains("href=\"../"));
            assert!(page.contains(&format!("<title>{}</title>", escape(fmu.info.model_name))));
            assert!(page.contains("<h2 id=\"how-to-connect\">How to connect</h2>"));
            // No heading id twice.
            let ids: Vec<&str> = page.split(" id=\"").skip(1).collect();
            let unique: std::collections::BTreeSet<&str> =
                ids.iter().map(|s| &s[..s.find('"').unwrap()]).collect();
            assert_eq!(unique.len(), ids.len(), "{}", fmu.readme());
        }
    }

    /// The page names the project, its version (each FMU's `version`) and its URL, the one
    /// of the root `Cargo.toml`.
    #[test]
    fn page_names_the_project() {
        let cargo = std::fs::read_to_string(crate::project_root().join("Cargo.toml")).unwrap();
        assert!(cargo.contains(&format!("repository = \"{REPOSITORY}\"")));
        assert!(cargo.contains(&format!("version = \"{VERSION}\"")));
        assert!(REPOSITORY.starts_with("https://"));
        for fmu in crate::fmu::FMUS {
            assert_eq!(fmu.info.version, VERSION, "{}", fmu.id());
            let page = page(fmu.info, None).unwrap();
            assert!(page.contains(&format!("<a href=\"{REPOSITORY}\">{PROJECT}</a> {VERSION}")));
        }
        let mut other = fmu_registry::plant::PLANT;
        other.version = "9.9.9";
        let err = page(&other, None).unwrap_err();
        assert!(err.contains("9.9.9"), "{err}");
    }

    #[test]
    fn page_lists_every_variable() {
        let info = &fmu_registry::plant::PLANT;
        let page = page(info, None).unwrap();
        for v in info.variables {
            assert!(page.contains(&format!("<td><code>{}</code></td>", escape(v.name))));
        }
        assert!(page.contains(&escape(info.description)));
        assert!(!page.contains("<script"));
    }
}
