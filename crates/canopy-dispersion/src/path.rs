//! Dotted paths into a YAML document (`lines.riser.stiffness_n_per_m`, `atmosphere.wind.east_mps[2]`)
//! and the three ways of applying a number at one.

use crate::raw::Apply;
use serde_yaml::{Mapping, Number, Value};

/// One step of a path: a mapping key or a sequence index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

/// A parsed path and its text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct DocPath {
    pub text: String,
    pub segs: Vec<Seg>,
}

/// What is found at a path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Found {
    /// A number.
    Number,
    /// A sequence whose elements are all numbers.
    Numbers,
    /// A mapping.
    Mapping,
    /// A missing final mapping key (or a null value) under an existing mapping.
    Creatable,
    /// Anything else (text, booleans, nested sequences, ...), described.
    Other(&'static str),
}

impl DocPath {
    /// Parses `a.b[2].c`; keys are non-empty and may not contain `.`, `[` or `]`.
    pub fn parse(text: &str) -> Result<DocPath, String> {
        let bad = |why: &str| Err(format!("bad path `{text}`: {why}"));
        if text.trim().is_empty() {
            return bad("empty");
        }
        let mut segs = Vec::new();
        for piece in text.split('.') {
            let (name, mut rest) = match piece.find('[') {
                Some(i) => (&piece[..i], &piece[i..]),
                None => (piece, ""),
            };
            if name.is_empty() || name.contains(']') || name.trim() != name {
                return bad("every dot-separated part needs a key name (no spaces or brackets)");
            }
            segs.push(Seg::Key(name.to_string()));
            while !rest.is_empty() {
                let Some(close) = rest.find(']') else {
                    return bad("unclosed `[`");
                };
                if !rest.starts_with('[') {
                    return bad("text after `]` must be `[` or `.`");
                }
                let Ok(i) = rest[1..close].parse::<usize>() else {
                    return bad("an index must be a non-negative integer");
                };
                segs.push(Seg::Index(i));
                rest = &rest[close + 1..];
            }
        }
        Ok(DocPath {
            text: text.to_string(),
            segs,
        })
    }

    fn prefix(&self, n: usize) -> String {
        let mut s = String::new();
        for seg in &self.segs[..n] {
            match seg {
                Seg::Key(k) if s.is_empty() => s.push_str(k),
                Seg::Key(k) => {
                    s.push('.');
                    s.push_str(k);
                }
                Seg::Index(i) => s.push_str(&format!("[{i}]")),
            }
        }
        s
    }

    fn missing(&self, n: usize, parent: &Value) -> String {
        let at = if n == 0 {
            "the top level".to_string()
        } else {
            format!("`{}`", self.prefix(n))
        };
        match (&self.segs[n], parent) {
            (Seg::Key(k), Value::Mapping(m)) => {
                let keys = m.keys().filter_map(Value::as_str);
                let hint = canopy_config::did_you_mean(k, keys)
                    .map_or(String::new(), |c| format!("; did you mean `{c}`?"));
                format!(
                    "`{}` is not in the scenario: no key `{k}` under {at}{hint}",
                    self.text
                )
            }
            (Seg::Index(i), Value::Sequence(s)) => {
                format!(
                    "`{}` is not in the scenario: index {i} is past the end of {at} ({} elements)",
                    self.text,
                    s.len()
                )
            }
            (Seg::Key(k), v) => format!(
                "`{}` is not in the scenario: {at} is {}, not a mapping with key `{k}`",
                self.text,
                describe(v)
            ),
            (Seg::Index(i), v) => format!(
                "`{}` is not in the scenario: {at} is {}, not a sequence with index {i}",
                self.text,
                describe(v)
            ),
        }
    }

    /// Walks to the parent of the final step.
    fn parent<'a>(&self, doc: &'a Value) -> Result<&'a Value, String> {
        let mut v = doc;
        for (n, seg) in self.segs[..self.segs.len() - 1].iter().enumerate() {
            v = step(v, seg).ok_or_else(|| self.missing(n, v))?;
        }
        Ok(v)
    }

    /// What the path holds in `doc`, or why it cannot be reached.
    pub fn find(&self, doc: &Value) -> Result<Found, String> {
        let parent = self.parent(doc)?;
        let last = self.segs.last().expect("a parsed path has a segment");
        match step(parent, last) {
            Some(v) => Ok(classify(v)),
            None if matches!((last, parent), (Seg::Key(_), Value::Mapping(_))) => {
                Ok(Found::Creatable)
            }
            None => Err(self.missing(self.segs.len() - 1, parent)),
        }
    }

    /// The value at the path (None: a missing final mapping key), or why it cannot be reached.
    pub fn get<'a>(&self, doc: &'a Value) -> Result<Option<&'a Value>, String> {
        let parent = self.parent(doc)?;
        let last = self.segs.last().expect("a parsed path has a segment");
        match step(parent, last) {
            Some(v) => Ok(Some(v)),
            None if matches!((last, parent), (Seg::Key(_), Value::Mapping(_))) => Ok(None),
            None => Err(self.missing(self.segs.len() - 1, parent)),
        }
    }

    /// Whether a key the scenario does not set may be set here: the scenario with a number (or
    /// an altitude profile) written at the path must still be a scenario, so that a misspelt
    /// key is refused here, with a suggestion, rather than fail every run of a campaign.
    fn settable(&self, doc: &Value, profile: bool) -> Result<(), String> {
        let mut trial = doc.clone();
        let written = if profile {
            self.apply_profile_unchecked(&mut trial, &[0.0, 1.0], &[1.0, 1.0])
        } else {
            self.slot_mut(&mut trial).map(|slot| *slot = num(1.0))
        };
        written?;
        canopy_config::check_document(&trial).map_err(|m| {
            let m = m
                .strip_prefix(&format!("{}: ", self.text))
                .map_or(m.clone(), str::to_string);
            format!(
                "`{}` is not in the scenario, and cannot be set there: {m}",
                self.text
            )
        })
    }

    /// [`Self::check`], and for a key the scenario does not set, that the scenario format has
    /// it there (what a dispersion file is checked with once, when it is loaded).
    pub fn check_on_load(&self, doc: &Value, apply: Apply, profile: bool) -> Result<(), String> {
        // a document that is no scenario (a test's fragment) has no format to check against
        if self.find(doc)? == Found::Creatable && canopy_config::check_document(doc).is_ok() {
            self.settable(doc, profile)?;
        }
        self.check(doc, apply, profile)
    }

    /// Checks that `apply` of a number (`profile` false) or of an altitude profile mapping
    /// (`profile` true) can be made at this path of `doc`.
    pub fn check(&self, doc: &Value, apply: Apply, profile: bool) -> Result<(), String> {
        let found = self.find(doc)?;
        let p = &self.text;
        match (apply, found) {
            (Apply::Absolute, Found::Creatable) => Ok(()),
            (Apply::Absolute, Found::Mapping) if profile => Ok(()),
            (Apply::Absolute, Found::Number) if !profile => Ok(()),
            (Apply::Absolute, Found::Numbers | Found::Other("a sequence")) => Err(format!(
                "`{p}` is a sequence; `apply: absolute` cannot set a sequence from one draw (use delta or scale, or index one element)"
            )),
            (Apply::Absolute, f) => Err(format!(
                "`{p}` holds {}, which an {} cannot replace",
                found_name(f),
                if profile {
                    "altitude profile"
                } else {
                    "absolute number"
                }
            )),
            (_, Found::Creatable) => Err(format!(
                "`{p}` is not set in the scenario; `apply: {}` needs a number there to change: set it in the scenario, or draw the value itself with `apply: absolute`",
                apply.name()
            )),
            (_, Found::Number | Found::Numbers) => Ok(()),
            (_, f) => Err(format!(
                "`{p}` holds {}; `apply: {}` needs a number or a sequence of numbers",
                found_name(f),
                apply.name()
            )),
        }
    }

    /// The slot at the path, created (as null) when it is a missing final mapping key.
    fn slot_mut<'a>(&self, doc: &'a mut Value) -> Result<&'a mut Value, String> {
        // locate first with shared borrows so error messages can describe the document
        let n = self.segs.len();
        {
            let parent = self.parent(doc)?;
            match (&self.segs[n - 1], parent) {
                (Seg::Key(_), Value::Mapping(_)) => {}
                (Seg::Index(i), Value::Sequence(s)) if *i < s.len() => {}
                (_, p) => return Err(self.missing(n - 1, p)),
            }
        }
        let mut v = doc;
        for seg in &self.segs[..n - 1] {
            v = step_mut(v, seg).expect("checked above");
        }
        Ok(match (&self.segs[n - 1], v) {
            (Seg::Key(k), Value::Mapping(m)) => {
                m.entry(Value::String(k.clone())).or_insert(Value::Null)
            }
            (Seg::Index(i), Value::Sequence(s)) => &mut s[*i],
            _ => unreachable!("checked above"),
        })
    }

    /// Applies one drawn number.
    pub fn apply_number(&self, doc: &mut Value, apply: Apply, x: f64) -> Result<(), String> {
        self.check(doc, apply, false)?;
        let slot = self.slot_mut(doc)?;
        let op = |old: f64| match apply {
            Apply::Absolute => x,
            Apply::Delta => old + x,
            Apply::Scale => old * x,
        };
        match slot {
            Value::Sequence(items) => {
                for item in items.iter_mut() {
                    let old = item.as_f64().expect("checked: numbers only");
                    *item = num(op(old));
                }
            }
            other => {
                let old = other.as_f64().unwrap_or(0.0);
                *other = num(op(old));
            }
        }
        Ok(())
    }

    /// Replaces the value at the path with `value` (a missing final mapping key is created).
    pub fn set_value(&self, doc: &mut Value, value: Value) -> Result<(), String> {
        *self.slot_mut(doc)? = value;
        Ok(())
    }

    /// Writes `{altitude_m: [...], factor: [...]}` at the path.
    pub fn apply_profile(
        &self,
        doc: &mut Value,
        altitude_m: &[f64],
        factor: &[f64],
    ) -> Result<(), String> {
        self.check(doc, Apply::Absolute, true)?;
        self.apply_profile_unchecked(doc, altitude_m, factor)
    }

    /// [`Self::apply_profile`] without the check.
    fn apply_profile_unchecked(
        &self,
        doc: &mut Value,
        altitude_m: &[f64],
        factor: &[f64],
    ) -> Result<(), String> {
        let slot = self.slot_mut(doc)?;
        let mut m = Mapping::new();
        m.insert(
            Value::String("altitude_m".into()),
            Value::Sequence(altitude_m.iter().map(|a| num(*a)).collect()),
        );
        m.insert(
            Value::String("factor".into()),
            Value::Sequence(factor.iter().map(|f| num(*f)).collect()),
        );
        *slot = Value::Mapping(m);
        Ok(())
    }
}

fn num(x: f64) -> Value {
    Value::Number(Number::from(x))
}

fn step<'a>(v: &'a Value, seg: &Seg) -> Option<&'a Value> {
    match (seg, v) {
        (Seg::Key(k), Value::Mapping(m)) => m.get(k.as_str()),
        (Seg::Index(i), Value::Sequence(s)) => s.get(*i),
        _ => None,
    }
}

fn step_mut<'a>(v: &'a mut Value, seg: &Seg) -> Option<&'a mut Value> {
    match (seg, v) {
        (Seg::Key(k), Value::Mapping(m)) => m.get_mut(k.as_str()),
        (Seg::Index(i), Value::Sequence(s)) => s.get_mut(*i),
        _ => None,
    }
}

fn classify(v: &Value) -> Found {
    match v {
        Value::Null => Found::Creatable,
        Value::Number(_) => Found::Number,
        Value::Sequence(s) if !s.is_empty() && s.iter().all(|x| matches!(x, Value::Number(_))) => {
            Found::Numbers
        }
        Value::Mapping(_) => Found::Mapping,
        other => Found::Other(describe(other)),
    }
}

pub(crate) fn describe(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "text",
        Value::Sequence(_) => "a sequence",
        Value::Mapping(_) => "a mapping",
        Value::Tagged(_) => "a tagged value",
    }
}

fn found_name(f: Found) -> &'static str {
    match f {
        Found::Number => "a number",
        Found::Numbers => "a sequence of numbers",
        Found::Mapping => "a mapping",
        Found::Creatable => "nothing",
        Found::Other(d) => d,
    }
}
