//! The shape of a scenario file, checked on the parsed TOML before anything is typed:
//! every syntax error, unknown key and value of the wrong type at once, each with its
//! full key path, line and column. The keys found wrong are then dropped, so the typed
//! mirror (`file.rs`) can be read and validated too, and those problems join these.

use toml::de::{DeTable, DeValue};

/// What a key holds.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Number,
    Integer,
    Str,
    Bool,
    /// An array of numbers.
    Numbers,
    /// An array of arrays of numbers.
    NumberLists,
    Strings,
    Section(&'static [(&'static str, Kind)]),
    /// An array of tables (`[[obstacles]]`).
    Tables(&'static [(&'static str, Kind)]),
}

use Kind::*;

/// Keep in sync with `file.rs` (the typed mirror): same keys, same types.
const SCHEMA: &[(&str, Kind)] = &[
    ("name", Str),
    (
        "sim",
        Section(&[
            ("duration", Number),
            ("dt", Number),
            ("comm_period", Number),
            ("seed", Integer),
        ]),
    ),
    (
        "robots",
        Section(&[
            ("v_max", Number),
            ("v_min", Number),
            ("w_max", Number),
            ("comm_range", Number),
            ("body_radius", Number),
            ("lookahead", Number),
        ]),
    ),
    (
        "formation",
        Section(&[
            ("offsets", NumberLists),
            ("shape", Str),
            ("count", Integer),
            ("spacing", Number),
            ("columns", Integer),
            ("heading", Str),
            ("method", Str),
            ("leader", Integer),
            ("leader_speed", Number),
            ("gain", Number),
            ("point_distance", Number),
        ]),
    ),
    (
        "initial",
        Section(&[
            ("mode", Str),
            ("poses", NumberLists),
            ("region", NumberLists),
            ("center", Numbers),
            ("jitter", Number),
            ("heading_range", Numbers),
            ("speed_range", Numbers),
            ("require_connected", Bool),
        ]),
    ),
    ("sensor", Section(&[("range", Number), ("fov", Number)])),
    (
        "avoidance",
        Section(&[
            ("law", Str),
            ("clearance", Number),
            ("gain", Number),
            ("saturation", Number),
        ]),
    ),
    ("physics", Section(&[("obstacles", Str), ("robots", Str)])),
    (
        "separation",
        Section(&[
            ("enabled", Bool),
            ("range", Number),
            ("fov", Number),
            ("close", Number),
            ("margin", Number),
        ]),
    ),
    (
        "faults",
        Section(&[
            ("fail_robot", Integer),
            ("fail_at", Number),
            ("message_loss", Number),
            ("motion_noise", Number),
            ("heading_noise", Number),
            ("position_noise", Number),
        ]),
    ),
    (
        "obstacles",
        Tables(&[
            ("center", Numbers),
            ("radius", Number),
            ("polygon", NumberLists),
            ("wall", NumberLists),
            ("thickness", Number),
        ]),
    ),
    (
        "render",
        Section(&[
            ("width", Integer),
            ("height", Integer),
            ("fps", Number),
            ("camera", Str),
            ("view", NumberLists),
            ("trail", Number),
            ("layers", Strings),
            ("sensor_fill", Str),
        ]),
    ),
    ("telemetry", Section(&[("every", Integer), ("format", Str)])),
];

/// Line and column (1-based) of byte offset `at` of `text`.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// What a value is, in words.
fn what(v: &DeValue) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a number",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

fn is_number(v: &DeValue) -> bool {
    matches!(v, DeValue::Integer(_) | DeValue::Float(_))
}

/// The problems of the document's shape, and the key paths to drop (as segments: a
/// name, or an array index) before the typed mirror is read.
pub(super) struct Findings {
    /// In file order.
    pub problems: Vec<String>,
    pub drop: Vec<Vec<Segment>>,
}

#[derive(Clone, Debug, PartialEq)]
pub(super) enum Segment {
    Key(String),
    Index(usize),
}

struct Walk<'t> {
    text: &'t str,
    out: Findings,
    /// Where each problem is, to sort them into file order.
    at: Vec<usize>,
}

impl Walk<'_> {
    fn problem(&mut self, path: &[Segment], span: std::ops::Range<usize>, msg: String) {
        let (line, col) = line_col(self.text, span.start);
        self.at.push(span.start);
        self.out.problems.push(format!(
            "{} (line {line}, column {col}): {msg}",
            dotted(path)
        ));
        self.out.drop.push(path.to_vec());
    }

    fn table(&mut self, path: &[Segment], t: &DeTable, fields: &[(&str, Kind)]) {
        for (k, v) in t.iter() {
            let mut p = path.to_vec();
            p.push(Segment::Key(k.get_ref().to_string()));
            match fields
                .iter()
                .find(|(name, _)| *name == k.get_ref().as_ref())
            {
                Some(&(_, kind)) => self.value(&p, v.get_ref(), v.span(), kind),
                None => {
                    let keys: Vec<&str> = fields.iter().map(|f| f.0).collect();
                    let section = if path.is_empty() {
                        "the top level".to_string()
                    } else {
                        format!("[{}]", dotted(path))
                    };
                    self.problem(
                        &p,
                        k.span(),
                        format!(
                            "unknown key `{}`; {section} takes {}",
                            k.get_ref(),
                            keys.join(", ")
                        ),
                    );
                }
            }
        }
    }

    fn value(&mut self, path: &[Segment], v: &DeValue, span: std::ops::Range<usize>, kind: Kind) {
        let wrong = |w: &mut Self, want: &str| {
            w.problem(
                path,
                span.clone(),
                format!("must be {want} (got {})", what(v)),
            )
        };
        match (kind, v) {
            (Number, v) if is_number(v) => {}
            (Integer, DeValue::Integer(_)) | (Str, DeValue::String(_)) => {}
            (Bool, DeValue::Boolean(_)) => {}
            (Numbers, DeValue::Array(a)) => self.items(path, a, "a number", is_number),
            (Strings, DeValue::Array(a)) => {
                self.items(path, a, "a string", |v| matches!(v, DeValue::String(_)))
            }
            (NumberLists, DeValue::Array(a)) => {
                let before = self.out.drop.len();
                for (i, item) in a.iter().enumerate() {
                    let mut p = path.to_vec();
                    p.push(Segment::Index(i));
                    self.value(&p, item.get_ref(), item.span(), Numbers);
                }
                // One bad item drops the whole list: a list one short would be read as
                // a different formation or start, with problems of its own.
                if self.out.drop.len() > before {
                    self.out.drop.truncate(before);
                    self.out.drop.push(path.to_vec());
                }
            }
            (Section(fields), DeValue::Table(t)) => self.table(path, t, fields),
            (Tables(fields), DeValue::Array(a)) => {
                for (i, item) in a.iter().enumerate() {
                    let mut p = path.to_vec();
                    p.push(Segment::Index(i));
                    match item.get_ref() {
                        DeValue::Table(t) => self.table(&p, t, fields),
                        other => {
                            let msg = format!("must be a table (got {})", what(other));
                            self.problem(&p, item.span(), msg)
                        }
                    }
                }
            }
            (Number, _) => wrong(self, "a number"),
            (Integer, _) => wrong(self, "a whole number"),
            (Str, _) => wrong(self, "a string"),
            (Bool, _) => wrong(self, "true or false"),
            (Numbers, _) => wrong(self, "an array of numbers"),
            (Strings, _) => wrong(self, "an array of strings"),
            (NumberLists, _) => wrong(self, "an array of [x, y, …] arrays"),
            (Section(_), _) => wrong(self, "a table"),
            (Tables(_), _) => wrong(self, "an array of tables ([[...]])"),
        }
    }

    /// Each item of an array must pass `ok`; the first that does not is reported.
    fn items(
        &mut self,
        path: &[Segment],
        a: &[toml::Spanned<DeValue>],
        want: &str,
        ok: impl Fn(&DeValue) -> bool,
    ) {
        if let Some((i, item)) = a.iter().enumerate().find(|(_, x)| !ok(x.get_ref())) {
            let mut p = path.to_vec();
            p.push(Segment::Index(i));
            let msg = format!("must be {want} (got {})", what(item.get_ref()));
            // The whole array goes: its other items cannot be read as one list either.
            self.problem(&p, item.span(), msg);
            self.out.drop.pop();
            self.out.drop.push(path.to_vec());
        }
    }
}

/// `robots.v_max`, `obstacles.3.polygon.2`.
pub(super) fn dotted(path: &[Segment]) -> String {
    path.iter()
        .map(|s| match s {
            Segment::Key(k) => k.clone(),
            Segment::Index(i) => i.to_string(),
        })
        .collect::<Vec<_>>()
        .join(".")
}

/// Checks the parsed document against the schema.
pub(super) fn check(text: &str, doc: &DeTable) -> Findings {
    let mut w = Walk {
        text,
        out: Findings {
            problems: Vec::new(),
            drop: Vec::new(),
        },
        at: Vec::new(),
    };
    w.table(&[], doc, SCHEMA);
    let mut order: Vec<usize> = (0..w.at.len()).collect();
    order.sort_by_key(|&i| (w.at[i], i));
    let problems = order.iter().map(|&i| w.out.problems[i].clone()).collect();
    Findings {
        problems,
        drop: w.out.drop,
    }
}

/// Removes the entry at `path` from `table`, if it is there.
pub(super) fn remove(table: &mut toml::Table, path: &[Segment]) {
    fn go(v: &mut toml::Value, path: &[Segment]) {
        match (v, path) {
            (toml::Value::Table(t), [Segment::Key(k)]) => {
                t.remove(k);
            }
            (toml::Value::Table(t), [Segment::Key(k), rest @ ..]) => {
                if let Some(v) = t.get_mut(k) {
                    go(v, rest);
                }
            }
            (toml::Value::Array(a), [Segment::Index(i)]) if *i < a.len() => {
                a.remove(*i);
            }
            (toml::Value::Array(a), [Segment::Index(i), rest @ ..]) => {
                if let Some(v) = a.get_mut(*i) {
                    go(v, rest);
                }
            }
            _ => {}
        }
    }
    let mut root = toml::Value::Table(std::mem::take(table));
    go(&mut root, path);
    if let toml::Value::Table(t) = root {
        *table = t;
    }
}

/// A key a sweep's `[grid]` may set (`robots.comm_range`, `obstacles.0.radius`): what
/// it holds, for checking the grid's values before any run.
#[derive(Clone, Copy, Debug)]
pub struct Leaf(Kind);

/// Splits a dotted key path into segments; a segment of digits indexes an array of
/// tables (`obstacles.0`).
pub(super) fn segments(path: &str) -> Vec<Segment> {
    path.split('.')
        .map(|s| match s.parse::<usize>() {
            Ok(i) if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) => Segment::Index(i),
            _ => Segment::Key(s.to_string()),
        })
        .collect()
}

/// The scenario key at `path`, or why there is none.
pub fn leaf(path: &str) -> Result<Leaf, String> {
    let segs = segments(path);
    let mut fields = SCHEMA;
    let mut walked: Vec<Segment> = Vec::new();
    let mut i = 0;
    while i < segs.len() {
        let Segment::Key(k) = &segs[i] else {
            return Err(format!(
                "`{}` is not a key name at `{}`",
                dotted(&segs[i..=i]),
                dotted(&walked)
            ));
        };
        let here = if walked.is_empty() {
            "the top level".to_string()
        } else {
            format!("[{}]", dotted(&walked))
        };
        let Some(&(_, kind)) = fields.iter().find(|(name, _)| name == k) else {
            let keys: Vec<&str> = fields.iter().map(|f| f.0).collect();
            return Err(format!(
                "no scenario key `{k}`; {here} takes {}",
                keys.join(", ")
            ));
        };
        walked.push(segs[i].clone());
        i += 1;
        match kind {
            Section(f) => {
                if i == segs.len() {
                    return Err(format!(
                        "`{path}` is a whole section; name one of its keys ({})",
                        f.iter().map(|x| x.0).collect::<Vec<_>>().join(", ")
                    ));
                }
                fields = f;
            }
            Tables(f) => match segs.get(i) {
                Some(Segment::Index(_)) if i + 1 < segs.len() => {
                    walked.push(segs[i].clone());
                    i += 1;
                    fields = f;
                }
                _ => {
                    return Err(format!(
                    "`{}` is a list of tables; name an item and one of its keys, such as `{}.0.{}`",
                    dotted(&walked),
                    dotted(&walked),
                    f[0].0
                ))
                }
            },
            leaf if i == segs.len() => return Ok(Leaf(leaf)),
            _ => {
                return Err(format!(
                    "`{}` holds a value, not keys; `{}` goes no deeper",
                    dotted(&walked),
                    dotted(&segs[i..])
                ))
            }
        }
    }
    Err(format!("`{path}` names no key"))
}

impl Leaf {
    /// Whether `v` has this key's type; the message says what it must be.
    pub fn accepts(&self, v: &toml::Value) -> Result<(), String> {
        use toml::Value as V;
        let num = |v: &V| matches!(v, V::Integer(_) | V::Float(_));
        let nums = |v: &V| matches!(v, V::Array(a) if a.iter().all(num));
        let ok = match self.0 {
            Number => num(v),
            Integer => matches!(v, V::Integer(_)),
            Str => matches!(v, V::String(_)),
            Bool => matches!(v, V::Boolean(_)),
            Numbers => nums(v),
            Strings => matches!(v, V::Array(a) if a.iter().all(|x| matches!(x, V::String(_)))),
            NumberLists => matches!(v, V::Array(a) if a.iter().all(nums)),
            Section(_) | Tables(_) => false,
        };
        if ok {
            return Ok(());
        }
        let want = match self.0 {
            Number => "a number",
            Integer => "a whole number",
            Str => "a string",
            Bool => "true or false",
            Numbers => "an array of numbers",
            Strings => "an array of strings",
            NumberLists => "an array of [x, y, …] arrays",
            Section(_) | Tables(_) => "a value",
        };
        Err(format!("must be {want} (got {})", v.type_str()))
    }
}

/// Sets the value at `path` in `table`, creating sections that are missing. An array
/// item must already exist (a sweep changes obstacles, it does not invent them).
pub fn set(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), String> {
    let segs = segments(path);
    let mut cur = table;
    let mut k = 0;
    while k + 1 < segs.len() {
        let next = match (&segs[k], segs.get(k + 1)) {
            (Segment::Key(name), Some(Segment::Index(i))) => {
                let items = match cur.get_mut(name) {
                    Some(toml::Value::Array(a)) => a,
                    _ => {
                        return Err(format!(
                            "the base scenario has no `{name}`, so there is no item {i} to change"
                        ))
                    }
                };
                let len = items.len();
                k += 1;
                match items.get_mut(*i) {
                    Some(toml::Value::Table(t)) => t,
                    _ => {
                        return Err(format!(
                            "the base scenario has {len} item{} in `{name}`, so there is no item {i} (items count from 0)",
                            if len == 1 { "" } else { "s" }
                        ))
                    }
                }
            }
            (Segment::Key(name), _) => {
                let entry = cur
                    .entry(name.clone())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                match entry {
                    toml::Value::Table(t) => t,
                    _ => return Err(format!("`{name}` in the base scenario is not a table")),
                }
            }
            (Segment::Index(_), _) => return Err(format!("`{path}` names no key")),
        };
        cur = next;
        k += 1;
    }
    match segs.last() {
        Some(Segment::Key(name)) => {
            cur.insert(name.clone(), value);
            Ok(())
        }
        _ => Err(format!("`{path}` names no key")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn findings(text: &str) -> Vec<String> {
        let (doc, errors) = DeTable::parse_recoverable(text);
        assert!(errors.is_empty(), "{errors:?}");
        check(text, doc.get_ref()).problems
    }

    #[test]
    fn every_wrong_key_at_once_with_its_path_and_place() {
        let p = findings(
            "bogus = 1\n[sim]\ndt = \"slow\"\nduration = 5.0\n[robots]\nv_max = \"fast\"\n[[obstacles]]\ncenter = [1, \"x\"]\nradius = 1\nshape = 2\n",
        );
        assert_eq!(
            p,
            [
                "bogus (line 1, column 1): unknown key `bogus`; the top level takes name, sim, robots, formation, initial, sensor, avoidance, physics, separation, faults, obstacles, render, telemetry",
                "sim.dt (line 3, column 6): must be a number (got a string)",
                "robots.v_max (line 6, column 9): must be a number (got a string)",
                "obstacles.0.center.1 (line 8, column 14): must be a number (got a string)",
                "obstacles.0.shape (line 10, column 1): unknown key `shape`; [obstacles.0] takes center, radius, polygon, wall, thickness",
            ]
        );
    }

    #[test]
    fn dropped_keys_leave_a_readable_table() {
        let text = "[sim]\ndt = \"slow\"\nduration = 5.0\n";
        let (doc, _) = DeTable::parse_recoverable(text);
        let f = check(text, doc.get_ref());
        let mut t: toml::Table = text.parse().unwrap();
        for p in &f.drop {
            remove(&mut t, p);
        }
        assert_eq!(t.to_string().trim(), "[sim]\nduration = 5.0");
    }

    #[test]
    fn line_and_column_count_characters() {
        assert_eq!(line_col("ab\ncdé\nx", 7), (2, 4));
        assert_eq!(line_col("", 0), (1, 1));
    }

    #[test]
    fn sweep_keys_resolve_to_leaves_and_are_set_in_place() {
        assert!(leaf("robots.comm_range").is_ok());
        assert!(leaf("obstacles.0.radius").is_ok());
        assert!(leaf("avoidance.law")
            .unwrap()
            .accepts(&toml::Value::Float(1.0))
            .is_err());
        assert!(leaf("robots.comm_range")
            .unwrap()
            .accepts(&toml::Value::Integer(2))
            .is_ok());
        for (bad, why) in [
            ("robots.range", "no scenario key `range`"),
            ("robots", "is a whole section"),
            ("obstacles.radius", "is a list of tables"),
            ("sim.dt.x", "goes no deeper"),
        ] {
            let e = leaf(bad).unwrap_err();
            assert!(e.contains(why), "{bad}: {e}");
        }
        let mut t: toml::Table = "[[obstacles]]\ncenter = [1, 2]\nradius = 1.0\n"
            .parse()
            .unwrap();
        set(&mut t, "obstacles.0.radius", toml::Value::Float(3.0)).unwrap();
        set(&mut t, "robots.comm_range", toml::Value::Float(1.5)).unwrap();
        assert_eq!(t["obstacles"][0]["radius"].as_float(), Some(3.0));
        assert_eq!(t["robots"]["comm_range"].as_float(), Some(1.5));
        let e = set(&mut t, "obstacles.1.radius", toml::Value::Float(3.0)).unwrap_err();
        assert!(e.contains("has 1 item in `obstacles`"), "{e}");
    }
}
