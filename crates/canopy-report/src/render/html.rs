//! The document as one self-contained HTML page (styles inline, figures embedded as PNG data).
//!
//! The page is a maud template: every string spliced into it (names from the scenario, table
//! cells, captions) is escaped by the template engine; only the page's own style sheet goes in
//! unescaped.

use super::*;
use base64::Engine;
use maud::{DOCTYPE, Markup, PreEscaped, Render, html};
use std::collections::HashMap;
use std::path::Path;

/// A piece of a paragraph, list item, cell or caption.
#[derive(Debug, PartialEq)]
enum Inline<'a> {
    /// Plain text.
    Text(&'a str),
    /// A `code` span.
    Code(&'a str),
    /// A [text](#anchor) link to an anchor in the page.
    Link { text: &'a str, anchor: &'a str },
}

/// Splits the inline markup shared by both renderers, `code` spans and [text](#anchor) links,
/// into its pieces; an unclosed span or link is plain text.
fn inline(s: &str) -> Vec<Inline<'_>> {
    fn text<'a>(out: &mut Vec<Inline<'a>>, t: &'a str) {
        if !t.is_empty() {
            out.push(Inline::Text(t));
        }
    }
    let mut out = Vec::new();
    let mut rest = s;
    loop {
        let tick = rest.find('`');
        let link = rest.find('[').filter(|&i| rest[i..].contains("](#"));
        match (tick, link) {
            (Some(t), l) if l.is_none_or(|l| t < l) => {
                text(&mut out, &rest[..t]);
                let after = &rest[t + 1..];
                let Some(end) = after.find('`') else {
                    text(&mut out, &rest[t..]);
                    break;
                };
                out.push(Inline::Code(&after[..end]));
                rest = &after[end + 1..];
            }
            (_, Some(l)) => {
                text(&mut out, &rest[..l]);
                let after = &rest[l + 1..];
                let (Some(mid), Some(close)) = (
                    after.find("](#"),
                    after
                        .find("](#")
                        .and_then(|m| after[m..].find(')').map(|c| m + c)),
                ) else {
                    text(&mut out, &rest[l..]);
                    break;
                };
                out.push(Inline::Link {
                    text: &after[..mid],
                    anchor: &after[mid + 3..close],
                });
                rest = &after[close + 1..];
            }
            _ => {
                text(&mut out, rest);
                break;
            }
        }
    }
    out
}

/// Text with inline markup, rendered as HTML.
struct Rich<'a>(&'a str);

impl Render for Rich<'_> {
    fn render(&self) -> Markup {
        html! {
            @for piece in inline(self.0) {
                @match piece {
                    Inline::Text(t) => (t),
                    Inline::Code(c) => code { (c) },
                    Inline::Link { text, anchor } => a href={ "#" (anchor) } { (text) },
                }
            }
        }
    }
}

const STYLE: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,Ubuntu,sans-serif;max-width:1180px;margin:2em auto;padding:0 1em;color:#1d1d1f;line-height:1.45}\
h1{font-size:1.7em}h2{border-bottom:2px solid #ddd;padding-bottom:.2em;margin-top:2em}\
table{border-collapse:collapse;margin:1em 0;font-size:.88em;display:block;overflow-x:auto}\
th,td{border:1px solid #d0d0d0;padding:.25em .55em;text-align:left;vertical-align:top}th{background:#f2f2f4}\
tr:nth-child(even) td{background:#fafafa}code{font-size:.92em;background:#f2f2f4;padding:0 .2em;border-radius:3px}\
figure{margin:1.5em 0}figure img{max-width:100%;height:auto;border:1px solid #e4e4e4}figcaption{font-size:.9em;color:#444}\
section.verdict{border:2px solid #b8b8c0;border-radius:8px;padding:.1em 1em .4em;margin:.6em 0 1.2em;background:#fbfbfd;font-size:.92em;line-height:1.3}\
section.verdict h2{margin-top:.4em;font-size:1.3em}section.verdict h3{margin:.6em 0 .2em;font-size:1.05em}section.verdict p{margin:.3em 0}\
section.verdict table{font-size:.84em;margin:.3em 0}section.verdict td,section.verdict th{padding:.1em .45em}section.verdict ul{margin:.2em 0;padding-left:1.3em}\
details{margin:.8em 0}summary{cursor:pointer;font-weight:600}body>h1{margin:.3em 0 .2em}";

/// A heading of level `level` (1 to 6; deeper levels are shown as 6).
fn heading(level: u8, text: &str, id: &str) -> Markup {
    match level {
        1 => html! { h1 id=(id) { (text) } },
        2 => html! { h2 id=(id) { (text) } },
        3 => html! { h3 id=(id) { (text) } },
        4 => html! { h4 id=(id) { (text) } },
        5 => html! { h5 id=(id) { (text) } },
        _ => html! { h6 id=(id) { (text) } },
    }
}

/// One block of the document; `figures` holds each figure's PNG, base64-encoded, by stem.
fn block(b: &Block, figures: &HashMap<&str, String>) -> Markup {
    html! {
        @match b {
            Block::Heading(level, text, id) => (heading(*level, text, id)),
            Block::Para(t) => p { (Rich(t)) },
            Block::List(items) => ul { @for i in items { li { (Rich(i)) } } },
            Block::Table(head, rows) => table {
                @if head.iter().any(|h| !h.is_empty()) {
                    thead { tr { @for h in head { th { (Rich(h)) } } } }
                }
                tbody { @for r in rows { tr { @for c in r { td { (Rich(c)) } } } } }
            },
            Block::Card(id, inner) => section id=(id) class="verdict" {
                @for b in inner { (block(b, figures)) }
            },
            Block::Fold(summary, inner) => details {
                summary { (Rich(summary)) }
                @for b in inner { (block(b, figures)) }
            },
            Block::Figure(stem, caption) => figure id={ "fig-" (stem) } {
                img
                    src={ "data:image/png;base64," (figures[stem.as_str()]) }
                    alt=(caption)
                    width="1000";
                figcaption {
                    (Rich(caption)) " "
                    a href={ "figures/" (stem) ".svg" } { "SVG" } " · "
                    a href={ "figures/" (stem) ".png" } { "PNG" }
                }
            },
        }
    }
}

/// Renders the document as one self-contained HTML page; figures are read from `figures` and
/// embedded.
pub(crate) fn html(doc: &[Block], figures: &Path) -> std::io::Result<String> {
    let title = doc.iter().find_map(|b| match b {
        Block::Heading(1, t, _) => Some(t.as_str()),
        _ => None,
    });
    let mut embedded = HashMap::new();
    let mut all = Vec::new();
    for b in doc {
        b.walk(&mut all);
    }
    for b in all {
        if let Block::Figure(stem, _) = b {
            let png = std::fs::read(figures.join(format!("{stem}.png")))?;
            let data = base64::engine::general_purpose::STANDARD.encode(png);
            embedded.insert(stem.as_str(), data);
        }
    }
    let page = html! {
        (DOCTYPE) "\n"
        html lang="en" {
            head {
                meta charset="utf-8";
                meta name="viewport" content="width=device-width, initial-scale=1";
                title { (title.unwrap_or_default()) }
                style { (PreEscaped(STYLE)) }
            }
            "\n"
            body {
                "\n"
                // one block a line, as a reader of the source expects
                @for b in doc { (block(b, &embedded)) "\n" }
            }
        }
        "\n"
    };
    Ok(page.into_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inline_markup_splits_into_code_links_and_text() {
        use Inline::*;
        assert_eq!(
            inline("a `b` [c](#d) e"),
            [
                Text("a "),
                Code("b"),
                Text(" "),
                Link {
                    text: "c",
                    anchor: "d"
                },
                Text(" e")
            ]
        );
        // unclosed spans and half links stay text
        assert_eq!(inline("x `y"), [Text("x "), Text("`y")]);
        assert_eq!(inline("r[a) b](#c"), [Text("r"), Text("[a) b](#c")]);
        assert_eq!(inline(""), []);
    }

    #[test]
    fn markup_in_text_is_escaped_and_markup_of_the_renderer_is_not() {
        let doc = [
            Block::Heading(1, "<i>&".into(), "t\"".into()),
            Block::Para("`<b>` [<u>](#\"x) <s>".into()),
        ];
        let page = html(&doc, Path::new("/nonexistent")).unwrap();
        assert!(page.contains("<title>&lt;i&gt;&amp;</title>"), "{page}");
        assert!(
            page.contains("<h1 id=\"t&quot;\">&lt;i&gt;&amp;</h1>"),
            "{page}"
        );
        assert!(
            page.contains(
                "<p><code>&lt;b&gt;</code> <a href=\"#&quot;x\">&lt;u&gt;</a> &lt;s&gt;</p>"
            ),
            "{page}"
        );
    }
}
