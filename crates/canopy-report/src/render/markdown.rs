//! The document as Markdown (the same tables as the HTML page).

use super::*;
use std::fmt::Write;

fn md_cell(s: &str) -> String {
    md_text(s).replace('|', "\\|").replace('\n', " ")
}

/// Markdown text with raw-HTML openings (`<b`, `</`, `<!`) from names in the data escaped, so a
/// renderer shows them instead of interpreting them; `<=` and the like stay readable.
fn md_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut chars = s.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '<'
            && chars
                .peek()
                .is_some_and(|n| n.is_ascii_alphabetic() || *n == '/' || *n == '!' || *n == '?')
        {
            out.push_str("&lt;");
        } else {
            out.push(c);
        }
    }
    out
}

/// Renders the document as Markdown, figures as links to `figures/`.
pub(crate) fn markdown(doc: &[Block]) -> String {
    let mut o = String::new();
    blocks(doc, &mut o);
    o
}

fn blocks(doc: &[Block], o: &mut String) {
    for b in doc {
        match b {
            Block::Card(_, inner) => blocks(inner, o),
            Block::Fold(summary, inner) => {
                let _ = writeln!(o, "**{}**\n", md_text(summary));
                blocks(inner, o);
            }
            Block::Heading(l, t, _) => {
                let _ = writeln!(o, "{} {}\n", "#".repeat(*l as usize), md_text(t));
            }
            Block::Para(t) => {
                let _ = writeln!(o, "{}\n", md_text(t));
            }
            Block::List(items) => {
                for i in items {
                    let _ = writeln!(o, "- {}", md_text(i));
                }
                o.push('\n');
            }
            Block::Table(head, rows) => {
                let _ = writeln!(
                    o,
                    "| {} |",
                    head.iter()
                        .map(|h| md_cell(h))
                        .collect::<Vec<_>>()
                        .join(" | ")
                );
                let _ = writeln!(o, "|{}|", vec!["---"; head.len()].join("|"));
                for r in rows {
                    let _ = writeln!(
                        o,
                        "| {} |",
                        r.iter().map(|c| md_cell(c)).collect::<Vec<_>>().join(" | ")
                    );
                }
                o.push('\n');
            }
            Block::Figure(stem, caption) => {
                let _ = writeln!(o, "![{}](figures/{stem}.png)\n", md_cell(caption));
            }
        }
    }
}
