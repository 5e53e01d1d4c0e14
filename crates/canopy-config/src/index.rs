//! Where each value of a YAML document sits: dotted field path → line and column.
//!
//! serde reports locations only for the errors it finds itself; checks made after
//! deserialisation (a negative stiffness, a line naming an unknown body) look their field path
//! up here so that every message can name `file:line:column`.

use saphyr_parser::{Event, Parser};
use std::collections::HashMap;

/// Most nesting accepted before a document is refused (protects the parser and the stack).
pub const MAX_DEPTH: usize = 64;

/// Line and column (1-based) of every node, by path (`a.b[2].c`).
#[derive(Debug, Default, Clone)]
pub struct PathIndex {
    map: HashMap<String, (usize, usize)>,
}

enum Frame {
    Map { path: String, key: Option<String> },
    Seq { path: String, next: usize },
}

/// A syntax problem found while indexing.
#[derive(Debug, Clone)]
pub struct IndexError {
    /// Line (1-based).
    pub line: usize,
    /// Column (1-based).
    pub col: usize,
    /// What is wrong.
    pub message: String,
}

fn child(parent: &str, key: &str) -> String {
    if parent.is_empty() { key.to_string() } else { format!("{parent}.{key}") }
}

impl PathIndex {
    /// Indexes a YAML document.
    pub fn build(text: &str) -> Result<Self, IndexError> {
        let mut idx = PathIndex::default();
        let mut stack: Vec<Frame> = Vec::new();
        let mut parser = Parser::new_from_str(text);
        while let Some(ev) = parser.next_event() {
            let (ev, span) = ev.map_err(|e| IndexError { line: e.marker().line(), col: e.marker().col() + 1, message: e.info().to_string() })?;
            let at = (span.start.line(), span.start.col() + 1);
            let starts_node = matches!(ev, Event::Scalar(..) | Event::MappingStart(..) | Event::SequenceStart(..) | Event::Alias(..));
            let mut node_path = None;
            if starts_node {
                match stack.last_mut() {
                    None => node_path = Some(String::new()),
                    Some(Frame::Seq { path, next }) => {
                        node_path = Some(format!("{path}[{next}]"));
                        *next += 1;
                    }
                    Some(Frame::Map { path, key }) => match key.take() {
                        Some(k) => node_path = Some(child(path, &k)),
                        None => {
                            // this node is a key
                            *key = Some(match &ev {
                                Event::Scalar(s, ..) => s.to_string(),
                                _ => "?".to_string(),
                            });
                        }
                    },
                }
            }
            if let Some(p) = &node_path {
                idx.map.entry(p.clone()).or_insert(at);
            }
            match ev {
                Event::MappingStart(..) | Event::SequenceStart(..) => {
                    if stack.len() >= MAX_DEPTH {
                        return Err(IndexError { line: at.0, col: at.1, message: format!("nested deeper than {MAX_DEPTH} levels") });
                    }
                    let path = node_path.unwrap_or_else(|| "?".into());
                    stack.push(if matches!(ev, Event::MappingStart(..)) { Frame::Map { path, key: None } } else { Frame::Seq { path, next: 0 } });
                }
                Event::MappingEnd | Event::SequenceEnd => {
                    stack.pop();
                }
                _ => {}
            }
        }
        Ok(idx)
    }

    /// Location of `path`, or of its nearest indexed ancestor.
    pub fn locate(&self, path: &str) -> Option<(usize, usize)> {
        let mut p = path.to_string();
        loop {
            if let Some(l) = self.map.get(&p) {
                return Some(*l);
            }
            let cut = p.rfind(['.', '[']);
            match cut {
                Some(i) => p.truncate(i),
                None => return self.map.get("").copied(),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_values() {
        let doc = "a:\n  b: 1\n  c:\n    - x: 2\n    - y: [3, 4]\n";
        let i = PathIndex::build(doc).unwrap();
        assert_eq!(i.locate("a.b"), Some((2, 6)));
        assert_eq!(i.locate("a.c[1].y[1]"), Some((5, 14)));
        assert_eq!(i.locate("a.c[0].x.missing"), Some((4, 10)));
    }
}
