//! Print-friendly HTML page from the design report's Markdown, parsed by `pulldown-cmark`
//! (CommonMark with pipe tables).
//!
//! All text is HTML-escaped, raw HTML in the Markdown included (the report carries user text: titles,
//! rope ids), so the page holds no markup the report did not write. Headings get stable anchors
//! (lower-case ASCII slugs of their text). A paragraph that is only an image `![caption](name.svg)`
//! whose name is one of the output set's SVGs becomes a `<figure>` that links that file (`<img src="name.svg">`, with the
//! SVG's own width and height); an unknown name leaves a visible "missing figure" note. The page has
//! embedded print-friendly CSS and no scripts, web fonts or links outside its own directory. Output
//! is deterministic.
//!
//! **Linked, not inlined.** The figures are files of the same output set (`report.md` links the
//! same files), so the page and its plots travel together as the directory. Inlining them made the
//! page a second copy of every plot: 1.8 MB of the 13 MB of the shipped reports, and the reports
//! budget (5 MB for everything under `reports/`) cannot hold both copies next to the case CSVs at
//! their rate. A linked SVG prints as the inline one did (the browser renders it as a vector image
//! at the page width; `width`/`height` keep its aspect ratio before it loads). What the page gives
//! up is being one file: copied out of its directory it shows the "missing" image frames.

use pulldown_cmark::{CowStr, Event, Options, Parser, Tag, TagEnd};
use std::fmt::Write as _;

/// Embedded style sheet: system fonts, compact bordered tables, figures that scale to the page
/// width, and print rules: A4 with margins, every top-level section (`h2`) after the first on a
/// new page, tables and figures never split across pages, a figure at most a page high.
const CSS: &str = "\
body{font-family:-apple-system,'Segoe UI',Roboto,'Helvetica Neue',Arial,sans-serif;\
line-height:1.45;color:#111;max-width:60rem;margin:0 auto;padding:1rem 1.5rem;}\n\
h1{font-size:1.7rem;border-bottom:2px solid #333;padding-bottom:.2rem;}\n\
h2{font-size:1.35rem;border-bottom:1px solid #999;padding-bottom:.15rem;margin-top:2rem;}\n\
h3{font-size:1.12rem;margin-top:1.4rem;}\n\
table{border-collapse:collapse;margin:.6rem 0 1rem;font-size:.92rem;}\n\
th,td{border:1px solid #888;padding:.22rem .5rem;vertical-align:top;}\n\
th{background:#e8e8e8;text-align:left;}\n\
tbody tr:nth-child(even){background:#f6f6f6;}\n\
code{font-family:ui-monospace,Menlo,Consolas,monospace;font-size:.9em;background:#f1f1f1;\
padding:0 .2em;}\n\
pre{background:#f4f4f4;border:1px solid #ccc;padding:.6rem;overflow-x:auto;}\n\
pre code{background:none;padding:0;}\n\
figure{margin:1rem 0;}\n\
figure img{max-width:100%;height:auto;display:block;}\n\
figcaption{font-size:.9rem;color:#333;margin-top:.3rem;}\n\
.missing{border:2px dashed #b00;color:#b00;padding:.6rem;}\n\
@page{size:A4;margin:16mm 14mm 16mm 16mm;}\n\
@media print{body{max-width:none;padding:0;font-size:10pt;line-height:1.35;}\
h2{page-break-before:always;break-before:page;margin-top:0;}\
h2:first-of-type{page-break-before:auto;break-before:auto;margin-top:1.2rem;}\
table,figure,pre,tr{page-break-inside:avoid;break-inside:avoid;}\
table{font-size:8.5pt;}th,td{padding:.12rem .3rem;}\
figure img{max-height:21cm;width:auto;max-width:100%;margin:0 auto;}\
thead{display:table-header-group;}h1,h2,h3{page-break-after:avoid;break-after:avoid;}\
p{orphans:3;widows:3;}\
tbody tr:nth-child(even){background:none;}th{background:#eee;}}\n";

/// Converts `md` to a complete HTML5 document titled `title` (used for `<title>` only; the body
/// starts with whatever `md` starts with).
///
/// `svgs` are the SVG files (name, document) written beside the page: a paragraph that is only
/// `![caption](name.svg)` becomes a `<figure>` with `<img src="name.svg">` when a file of that name
/// is among them (first match; its `width`/`height` copied from the SVG's root element) and the
/// escaped caption as `<figcaption>` and `alt` text.
pub fn markdown_to_html(title: &str, md: &str, svgs: &[(String, String)]) -> String {
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    out.push_str("<title>");
    out.push_str(&escape(title));
    out.push_str("</title>\n<style>\n");
    out.push_str(CSS);
    out.push_str("</style>\n</head>\n<body>\n");
    pulldown_cmark::html::push_html(&mut out, body_events(md, svgs).into_iter());
    out.push_str("</body>\n</html>\n");
    out
}

/// Escapes `&`, `<`, `>`, `"` and `'` for HTML text and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            other => out.push(other),
        }
    }
    out
}

/// The parsed document with the report's three rules applied: raw HTML as text, heading anchors,
/// image paragraphs as figures.
fn body_events<'a>(md: &'a str, svgs: &[(String, String)]) -> Vec<Event<'a>> {
    let events: Vec<Event<'a>> = Parser::new_ext(md, Options::ENABLE_TABLES)
        .map(|e| match e {
            Event::Html(h) | Event::InlineHtml(h) => Event::Text(h),
            other => other,
        })
        .collect();
    let mut out = Vec::with_capacity(events.len());
    let mut i = 0;
    while i < events.len() {
        if let Some((html, used)) = figure_at(&events[i..], svgs) {
            out.push(Event::Html(CowStr::from(html)));
            i += used;
            continue;
        }
        if let Event::Start(Tag::Heading { level, .. }) = &events[i] {
            let end = events[i..]
                .iter()
                .position(|e| matches!(e, Event::End(TagEnd::Heading(_))))
                .map_or(events.len(), |k| i + k);
            let text: String = events[i + 1..end]
                .iter()
                .filter_map(|e| match e {
                    Event::Text(t) | Event::Code(t) => Some(t.as_ref()),
                    _ => None,
                })
                .collect();
            out.push(Event::Start(Tag::Heading {
                level: *level,
                id: Some(CowStr::from(slug(&text))),
                classes: Vec::new(),
                attrs: Vec::new(),
            }));
            i += 1;
            continue;
        }
        out.push(events[i].clone());
        i += 1;
    }
    out
}

/// A paragraph holding only one image at the start of `events`: its `<figure>` and the number of
/// events it replaces.
fn figure_at(events: &[Event<'_>], svgs: &[(String, String)]) -> Option<(String, usize)> {
    let [Event::Start(Tag::Paragraph), Event::Start(Tag::Image { dest_url, .. }), rest @ ..] =
        events
    else {
        return None;
    };
    let end = rest
        .iter()
        .position(|e| matches!(e, Event::End(TagEnd::Image)))?;
    if !matches!(rest.get(end + 1), Some(Event::End(TagEnd::Paragraph))) {
        return None;
    }
    let caption: String = rest[..end]
        .iter()
        .filter_map(|e| match e {
            Event::Text(t) | Event::Code(t) => Some(t.as_ref()),
            _ => None,
        })
        .collect();
    Some((figure(&caption, dest_url, svgs), end + 4))
}

/// A figure: an image linking the SVG file named `name`, or a visible note when no SVG of the set
/// has that name.
fn figure(caption: &str, name: &str, svgs: &[(String, String)]) -> String {
    let mut out = String::from("<figure>\n");
    match svgs.iter().find(|(n, _)| n == name) {
        Some((_, svg)) => {
            let _ = write!(
                out,
                "<img src=\"{}\" alt=\"{}\"",
                escape(name),
                escape(caption)
            );
            for key in ["width", "height"] {
                if let Some(v) = root_attribute(svg, key) {
                    let _ = write!(out, " {key}=\"{}\"", escape(v));
                }
            }
            out.push_str(">\n");
        }
        None => {
            let _ = writeln!(
                out,
                "<p class=\"missing\">[missing figure: {}]</p>",
                escape(name)
            );
        }
    }
    if !caption.is_empty() {
        let _ = writeln!(out, "<figcaption>{}</figcaption>", escape(caption));
    }
    out.push_str("</figure>\n");
    out
}

/// The value of attribute `key` of an SVG document's root `<svg …>` element, if it is a plain
/// number (as the plots write `width="900"`); `None` otherwise.
fn root_attribute<'a>(svg: &'a str, key: &str) -> Option<&'a str> {
    let start = svg.find("<svg")?;
    let tag = &svg[start..start + svg[start..].find('>')?];
    let pattern = format!(" {key}=\"");
    let at = tag.find(&pattern)? + pattern.len();
    let value = &tag[at..at + tag[at..].find('"')?];
    (!value.is_empty() && value.chars().all(|c| c.is_ascii_digit() || c == '.')).then_some(value)
}

/// Heading anchor: lower-case ASCII letters and digits, other runs become one `-`.
fn slug(text: &str) -> String {
    let mut s = String::new();
    for c in text.chars() {
        if c.is_ascii_alphanumeric() {
            s.push(c.to_ascii_lowercase());
        } else if !s.ends_with('-') && !s.is_empty() {
            s.push('-');
        }
    }
    while s.ends_with('-') {
        s.pop();
    }
    if s.is_empty() {
        "section".to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(md: &str) -> String {
        let page = markdown_to_html("t", md, &[]);
        let start = page.find("<body>\n").expect("body") + 7;
        page[start..page.find("</body>").expect("end")].to_string()
    }

    /// Inline code keeps its content literal (escaped), bold wraps formatted text (CommonMark).
    #[test]
    fn inline_code_and_bold() {
        assert_eq!(
            body("a **b `c**` d** e"),
            "<p>a <strong>b <code>c**</code> d</strong> e</p>\n"
        );
        assert_eq!(body("`<x>`"), "<p><code>&lt;x&gt;</code></p>\n");
    }

    /// Raw HTML in the Markdown (user text such as a title) is shown as text, not markup.
    #[test]
    fn raw_html_is_text() {
        let b = body("# Lift <script>alert(1)</script>\n\nA <b>bold</b> rope id");
        assert!(!b.contains("<script>") && !b.contains("<b>"), "{b}");
        assert!(
            b.contains("&lt;script&gt;") && b.contains("&lt;b&gt;"),
            "{b}"
        );
    }

    /// Only a paragraph that is one image becomes a figure; headings get stable ASCII anchors.
    #[test]
    fn figures_and_anchors() {
        assert!(body("![Motion](m.svg)").contains("[missing figure: m.svg]"));
        assert!(!body("see ![a](b.svg) here").contains("<figure>"));
        assert_eq!(
            body("## Ride quality (case 1/4)"),
            "<h2 id=\"ride-quality-case-1-4\">Ride quality (case 1/4)</h2>\n"
        );
        assert_eq!(slug("Ride quality (case 1/4)"), "ride-quality-case-1-4");
    }
}
