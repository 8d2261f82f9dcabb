//! Field paths into a TOML file (`sections.deck.drag`, `deck.control_points[0].x_m`,
//! `damping.target_ratios[1][0]`): parsed once, strictly, and used to read and set a value in a
//! [`toml_edit`] document, which keeps every comment and the file's layout. The error messages
//! locate a file's fields by the same paths ([`super::SourceFile::locate`]), the calibration
//! sets its parameters by them, and a sweep varies any value of a bridge or vehicle file by them.
//! An index may list several elements (`arch_bridge.pier_heights_m[0,1,4,5]`): the path then
//! selects each of them ([`FieldPath::expand`]), and setting it sets every one, so one sweep
//! axis or declared input can move a group of values together.

use std::fmt;

use toml_edit::{DocumentMut, Item, Value};

/// One step of a path: a key of a table, or an index into an array (or array of tables).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    /// A table key.
    Key(String),
    /// An array index, from 0.
    Index(usize),
    /// Several array indices (`[0,1,4,5]`: at least two, distinct, increasing): a selection of
    /// elements, each set alike; it holds no single item to read.
    Indices(Vec<usize>),
}

/// A parsed field path: keys separated by dots, each followed by any number of `[index]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldPath {
    segments: Vec<Segment>,
}

impl FieldPath {
    /// Parses `a.b[3].c`: keys of letters, digits, `_` and `-`, indices of decimal digits.
    pub fn parse(text: &str) -> Result<FieldPath, String> {
        let mut segments = Vec::new();
        for part in text.split('.') {
            let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
            if key.is_empty()
                || !key
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                return Err(format!(
                    "`{text}`: `{part}` is not a key (expected letters, digits, `_` or `-`, then any `[index]`)"
                ));
            }
            segments.push(Segment::Key(key.to_string()));
            while !rest.is_empty() {
                let bad = || {
                    format!(
                        "`{text}`: `{part}` has a bad index (expected `[0]`, `[1]`, ..., or a list of increasing indices `[0,1,4]`)"
                    )
                };
                let (inside, after) = rest
                    .strip_prefix('[')
                    .and_then(|r| r.split_once(']'))
                    .ok_or_else(bad)?;
                rest = after;
                let indices = inside
                    .split(',')
                    .map(|i| {
                        (!i.is_empty() && i.bytes().all(|b| b.is_ascii_digit()))
                            .then(|| i.parse::<usize>().ok())
                            .flatten()
                    })
                    .collect::<Option<Vec<usize>>>()
                    .ok_or_else(bad)?;
                match indices.as_slice() {
                    [i] => segments.push(Segment::Index(*i)),
                    many if many.windows(2).all(|w| w[0] < w[1]) => {
                        segments.push(Segment::Indices(indices))
                    }
                    _ => return Err(bad()),
                }
            }
        }
        Ok(FieldPath { segments })
    }

    /// The steps, outermost first.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Whether the path selects several elements (an index list).
    pub fn is_selection(&self) -> bool {
        self.segments
            .iter()
            .any(|s| matches!(s, Segment::Indices(_)))
    }

    /// The single-element paths a selection stands for, in order (the path itself when it
    /// lists no indices).
    pub fn expand(&self) -> Vec<FieldPath> {
        let mut paths = vec![Vec::new()];
        for s in &self.segments {
            paths = match s {
                Segment::Indices(list) => paths
                    .iter()
                    .flat_map(|p: &Vec<Segment>| {
                        list.iter().map(move |i| {
                            let mut p = p.clone();
                            p.push(Segment::Index(*i));
                            p
                        })
                    })
                    .collect(),
                one => paths
                    .into_iter()
                    .map(|mut p| {
                        p.push(one.clone());
                        p
                    })
                    .collect(),
            };
        }
        paths
            .into_iter()
            .map(|segments| FieldPath { segments })
            .collect()
    }

    /// The item at this path of a document, if there is one (a selection has none).
    pub fn get<'d>(&self, doc: &'d DocumentMut) -> Option<&'d Item> {
        self.segments
            .iter()
            .try_fold(doc.as_item(), |item, s| match s {
                Segment::Key(k) => item.get(k.as_str()),
                Segment::Index(i) => item.get(*i),
                Segment::Indices(_) => None,
            })
    }

    fn get_mut<'d>(&self, doc: &'d mut DocumentMut) -> Option<&'d mut Item> {
        self.segments
            .iter()
            .try_fold(doc.as_item_mut(), |item, s| match s {
                Segment::Key(k) => item.get_mut(k.as_str()),
                Segment::Index(i) => item.get_mut(*i),
                Segment::Indices(_) => None,
            })
    }

    /// The number at this path (an integer read as a float), if there is one.
    pub fn number(&self, doc: &DocumentMut) -> Option<f64> {
        let value = self.get(doc)?.as_value()?;
        value
            .as_float()
            .or_else(|| value.as_integer().map(|i| i as f64))
    }

    /// Sets the value at this path, keeping its comments. The value must exist, except the last
    /// key of a table that does (a field the file leaves at its default). A float field given an
    /// integer gets the float (`2` into `drag = 1.3` writes `2.0`).
    pub fn set(&self, doc: &mut DocumentMut, value: Value) -> Result<(), String> {
        if self.is_selection() {
            return self
                .expand()
                .iter()
                .try_for_each(|p| p.set(doc, value.clone()));
        }
        // `get` first: toml_edit's `get_mut` inserts an empty item for a missing key.
        if self.get(doc).is_some() {
            let slot = self.get_mut(doc).expect("the item is there");
            let Some(old) = slot.as_value_mut() else {
                return Err(format!(
                    "`{self}` is a table in the file, not a value: set one of its fields"
                ));
            };
            let value = match (&*old, value) {
                (Value::Float(_), Value::Integer(i)) => Value::from(*i.value() as f64),
                (_, v) => v,
            };
            let decor = old.decor().clone();
            *old = value;
            *old.decor_mut() = decor;
            return Ok(());
        }
        let (last, parent) = self.segments.split_last().expect("a path has a key");
        let parent_path = FieldPath {
            segments: parent.to_vec(),
        };
        let parent = parent_path.get(doc);
        match (last, parent) {
            (Segment::Key(k), Some(item)) if item.is_table_like() => {
                let item = parent_path.get_mut(doc).expect("the parent is there");
                let table = item.as_table_like_mut().expect("checked");
                table.insert(k, Item::Value(value));
                Ok(())
            }
            (Segment::Index(i), Some(item)) if item.is_array() || item.is_array_of_tables() => Err(
                format!("`{self}`: index {i} is past the end of `{parent_path}` in the file"),
            ),
            _ => Err(format!("`{self}` names no field of the file")),
        }
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.segments.iter().enumerate() {
            match s {
                Segment::Key(k) if i == 0 => write!(f, "{k}")?,
                Segment::Key(k) => write!(f, ".{k}")?,
                Segment::Index(n) => write!(f, "[{n}]")?,
                Segment::Indices(list) => {
                    let list: Vec<String> = list.iter().map(usize::to_string).collect();
                    write!(f, "[{}]", list.join(","))?
                }
            }
        }
        Ok(())
    }
}

/// A value of the `toml` crate as a [`toml_edit`] value (tables inline).
pub fn edit_value(value: &toml::Value) -> Value {
    match value {
        toml::Value::String(s) => Value::from(s.as_str()),
        toml::Value::Integer(i) => Value::from(*i),
        toml::Value::Float(x) => Value::from(*x),
        toml::Value::Boolean(b) => Value::from(*b),
        toml::Value::Datetime(d) => Value::from(
            d.to_string()
                .parse::<toml_edit::Datetime>()
                .expect("a TOML datetime prints as one"),
        ),
        toml::Value::Array(a) => Value::Array(a.iter().map(edit_value).collect()),
        toml::Value::Table(t) => {
            Value::InlineTable(t.iter().map(|(k, v)| (k.as_str(), edit_value(v))).collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "\
# a file
[deck]
drag = 1.3 # ASSUMED
count = 4
points = [{ name = \"C1\", x_m = 78.5 }]
pairs = [[0.01, 0.874], [0.01, 4.607]]
[[piers]]
height_m = 7.0
";

    fn doc() -> DocumentMut {
        TEXT.parse().unwrap()
    }

    #[test]
    fn paths_parse_strictly_and_print_back() {
        for p in [
            "deck.drag",
            "deck.points[0].x_m",
            "deck.pairs[1][0]",
            "piers[0].height_m",
            "deck.pairs[0,1][0]",
        ] {
            assert_eq!(FieldPath::parse(p).unwrap().to_string(), p);
        }
        for bad in [
            "",
            "deck.",
            ".drag",
            "deck.pairs[",
            "deck.pairs[x]",
            "deck.pairs[]",
            "deck.pairs[1,0]",
            "deck.pairs[1,1]",
            "deck.pairs[0,]",
            "a b",
        ] {
            assert!(FieldPath::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn values_are_read_through_tables_arrays_and_arrays_of_tables() {
        let d = doc();
        let n = |p: &str| FieldPath::parse(p).unwrap().number(&d);
        assert_eq!(n("deck.drag"), Some(1.3));
        assert_eq!(n("deck.count"), Some(4.0));
        assert_eq!(n("deck.points[0].x_m"), Some(78.5));
        assert_eq!(n("deck.pairs[1][1]"), Some(4.607));
        assert_eq!(n("piers[0].height_m"), Some(7.0));
        assert_eq!(n("deck.pairs[2][0]"), None);
        assert_eq!(n("deck.lift"), None);
    }

    #[test]
    fn a_set_keeps_the_comments_and_the_float_type() {
        let mut d = doc();
        let set = |d: &mut DocumentMut, p: &str, v: toml::Value| {
            FieldPath::parse(p).unwrap().set(d, edit_value(&v))
        };
        set(&mut d, "deck.drag", toml::Value::Integer(2)).unwrap();
        set(&mut d, "deck.pairs[0][1]", toml::Value::Float(0.9)).unwrap();
        set(&mut d, "piers[0].height_m", toml::Value::Float(8.5)).unwrap();
        set(&mut d, "deck.lift", toml::Value::Float(-0.1)).unwrap();
        let text = d.to_string();
        assert!(text.contains("# a file"), "{text}");
        assert!(text.contains("drag = 2.0 # ASSUMED"), "{text}");
        assert!(text.contains("[[0.01, 0.9], [0.01, 4.607]]"), "{text}");
        assert!(text.contains("height_m = 8.5"), "{text}");
        assert!(text.contains("lift = -0.1"), "{text}");
        let e = set(&mut d, "deck.pairs[5][0]", toml::Value::Float(1.0)).unwrap_err();
        assert!(e.contains("names no field"), "{e}");
        let e = set(&mut d, "deck.pairs[5]", toml::Value::Float(1.0)).unwrap_err();
        assert!(e.contains("past the end of `deck.pairs`"), "{e}");
        let e = set(&mut d, "nothing.here", toml::Value::Float(1.0)).unwrap_err();
        assert!(e.contains("names no field"), "{e}");
        let e = set(&mut d, "deck", toml::Value::Float(1.0)).unwrap_err();
        assert!(e.contains("is a table"), "{e}");
    }

    #[test]
    fn an_index_list_selects_and_sets_each_element() {
        let mut d = doc();
        let p = FieldPath::parse("deck.pairs[0,1][0]").unwrap();
        assert!(p.is_selection());
        let each: Vec<String> = p.expand().iter().map(|p| p.to_string()).collect();
        assert_eq!(each, ["deck.pairs[0][0]", "deck.pairs[1][0]"]);
        assert_eq!(p.number(&d), None, "a selection holds no single number");
        p.set(&mut d, edit_value(&toml::Value::Float(0.02)))
            .unwrap();
        let text = d.to_string();
        assert!(text.contains("[[0.02, 0.874], [0.02, 4.607]]"), "{text}");
        let e = FieldPath::parse("deck.pairs[0,5]")
            .unwrap()
            .set(&mut d, edit_value(&toml::Value::Float(1.0)))
            .unwrap_err();
        assert!(e.contains("past the end of `deck.pairs`"), "{e}");
    }
}
