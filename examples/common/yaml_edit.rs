//! Editing one scalar of a scenario file in place, its comments kept: how the fitting
//! examples write what they fitted.

/// `text` with the scalar at `path` (nested mapping keys, two-space indentation, as the shipped
/// scenario is written) replaced by `value`, the rest of the line (its comment) kept. Panics when
/// the key is not there: the scenario must already hold every value the fit writes.
pub fn edit(text: &str, path: &[&str], value: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let indent = |l: &str| l.len() - l.trim_start().len();
    let mut from = 0;
    let mut to = lines.len();
    let mut found = None;
    for (depth, key) in path.iter().enumerate() {
        let want = 2 * depth;
        let hit = (from..to).find(|&i| {
            let l = lines[i];
            indent(l) == want && l.trim_start().starts_with(&format!("{key}:"))
        });
        let i =
            hit.unwrap_or_else(|| panic!("{} not found in the scenario", path[..=depth].join(".")));
        // the block ends at the next non-blank, non-comment line indented no deeper than the key
        let end = (i + 1..to)
            .find(|&j| {
                let t = lines[j].trim_start();
                !t.is_empty() && !t.starts_with('#') && indent(lines[j]) <= want
            })
            .unwrap_or(to);
        from = i + 1;
        to = end;
        found = Some(i);
    }
    let i = found.unwrap();
    let line = lines[i];
    let key = path.last().unwrap();
    let head = format!("{}{key}: ", " ".repeat(indent(line)));
    let rest = &line[head.len().min(line.len())..];
    let comment_at = rest.find(" #").unwrap_or(rest.len());
    let comment = &rest[comment_at..];
    // keep the comment's column when the new value fits before it
    let new = format!("{head}{value}");
    let pad = (head.len() + comment_at).saturating_sub(new.len());
    let replaced = format!(
        "{new}{}{comment}",
        " ".repeat(if comment.is_empty() { 0 } else { pad })
    );
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    out[i] = replaced;
    let mut s = out.join("\n");
    if text.ends_with('\n') {
        s.push('\n');
    }
    s
}
