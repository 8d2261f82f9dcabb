//! A decoder for messages of any `ros2msg` schema with `cdr` encoding (measured logs), into
//! dynamic [`Value`]s that field paths (`accel.z`, `values[3]`) select from.
//!
//! Supported: every primitive type (bool, byte, char, int8..uint64, float32, float64), strings
//! (and bounded strings), fixed arrays `T[N]`, sequences `T[]` and bounded sequences `T[<=N]`,
//! nested types defined in the schema text (sections after a `====` line, headed
//! `MSG: pkg/Type`), constants (skipped), default values (ignored). `builtin_interfaces/Time` and
//! `Duration` are known without a definition. Not supported: `wstring`.

use std::collections::HashMap;

use super::cdr::{CdrError, Cursor};

/// A decoded value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// Any number (integers are exact up to 2^53).
    Number(f64),
    /// bool.
    Bool(bool),
    /// string, char.
    String(String),
    /// An array or sequence.
    Array(Vec<Value>),
    /// A message: fields in schema order.
    Struct(Vec<(String, Value)>),
    /// A JSON null (JSON messages only).
    Null,
}

/// One step of a field path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PathStep {
    /// `.name`
    Field(String),
    /// `[i]`
    Index(usize),
}

/// Parses a field path such as `accel.z`, `values[3]`, `pose.position.x`, `data[2][0]`.
pub fn parse_path(path: &str) -> Result<Vec<PathStep>, String> {
    let mut steps = Vec::new();
    let mut rest = path.trim();
    if rest.is_empty() {
        return Err("the field path is empty".into());
    }
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix('[') {
            let close = r
                .find(']')
                .ok_or_else(|| format!("`{path}`: `[` without `]`"))?;
            let index: usize = r[..close]
                .trim()
                .parse()
                .map_err(|_| format!("`{path}`: `[{}]` is not an index", &r[..close]))?;
            steps.push(PathStep::Index(index));
            rest = &r[close + 1..];
        } else {
            let r = rest.strip_prefix('.').unwrap_or(rest);
            if steps.is_empty() && rest.starts_with('.') {
                return Err(format!("`{path}`: starts with `.`"));
            }
            let end = r.find(['.', '[']).unwrap_or(r.len());
            let name = &r[..end];
            if name.is_empty() {
                return Err(format!("`{path}`: empty field name"));
            }
            steps.push(PathStep::Field(name.to_string()));
            rest = &r[end..];
        }
    }
    Ok(steps)
}

impl Value {
    /// The value at a field path, or a message naming the first step that does not exist.
    pub fn get(&self, path: &[PathStep]) -> Result<&Value, String> {
        let mut v = self;
        let mut walked = String::new();
        for step in path {
            v = match (step, v) {
                (PathStep::Field(name), Value::Struct(fields)) => {
                    match fields.iter().find(|(n, _)| n == name) {
                        Some((_, x)) => x,
                        None => {
                            let names: Vec<&str> = fields.iter().map(|(n, _)| n.as_str()).collect();
                            return Err(format!(
                                "no field `{name}` in `{}` (it has: {})",
                                if walked.is_empty() {
                                    "<message>"
                                } else {
                                    &walked
                                },
                                names.join(", ")
                            ));
                        }
                    }
                }
                (PathStep::Index(i), Value::Array(items)) => match items.get(*i) {
                    Some(x) => x,
                    None => {
                        return Err(format!(
                            "index [{i}] is out of range: `{}` has {} entries",
                            if walked.is_empty() {
                                "<message>"
                            } else {
                                &walked
                            },
                            items.len()
                        ));
                    }
                },
                (PathStep::Field(name), other) => {
                    return Err(format!(
                        "`{}` is {}, not a message with a field `{name}`",
                        if walked.is_empty() {
                            "<message>"
                        } else {
                            &walked
                        },
                        other.kind()
                    ));
                }
                (PathStep::Index(i), other) => {
                    return Err(format!(
                        "`{}` is {}, not an array to index with [{i}]",
                        if walked.is_empty() {
                            "<message>"
                        } else {
                            &walked
                        },
                        other.kind()
                    ));
                }
            };
            match step {
                PathStep::Field(n) => {
                    if !walked.is_empty() {
                        walked.push('.');
                    }
                    walked.push_str(n);
                }
                PathStep::Index(i) => walked.push_str(&format!("[{i}]")),
            }
        }
        Ok(v)
    }

    /// What kind of value this is, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Number(_) => "a number",
            Value::Bool(_) => "a bool",
            Value::String(_) => "a string",
            Value::Array(_) => "an array",
            Value::Struct(_) => "a message",
            Value::Null => "null",
        }
    }

    /// From a JSON value.
    pub fn from_json(v: &serde_json::Value) -> Value {
        match v {
            serde_json::Value::Null => Value::Null,
            serde_json::Value::Bool(b) => Value::Bool(*b),
            serde_json::Value::Number(n) => Value::Number(n.as_f64().unwrap_or(f64::NAN)),
            serde_json::Value::String(s) => Value::String(s.clone()),
            serde_json::Value::Array(a) => Value::Array(a.iter().map(Value::from_json).collect()),
            serde_json::Value::Object(o) => Value::Struct(
                o.iter()
                    .map(|(k, v)| (k.clone(), Value::from_json(v)))
                    .collect(),
            ),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Prim {
    Bool,
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F32,
    F64,
    Str,
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Base {
    Prim(Prim),
    Named(String),
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Arity {
    One,
    Fixed(usize),
    Sequence,
}

#[derive(Clone, Debug)]
struct FieldDef {
    name: String,
    base: Base,
    arity: Arity,
}

/// A parsed `ros2msg` schema with its nested definitions.
#[derive(Clone, Debug)]
pub struct Ros2Schema {
    root: String,
    types: HashMap<String, Vec<FieldDef>>,
}

fn normalise(name: &str) -> String {
    // `pkg/msg/Type` and `pkg/Type` name the same type.
    let parts: Vec<&str> = name.split('/').collect();
    match parts.as_slice() {
        [pkg, "msg", ty] => format!("{pkg}/{ty}"),
        _ => name.to_string(),
    }
}

fn package_of(name: &str) -> Option<&str> {
    name.split('/').next().filter(|_| name.contains('/'))
}

fn prim(name: &str) -> Option<Prim> {
    Some(match name {
        "bool" => Prim::Bool,
        "byte" | "uint8" | "char" => Prim::U8,
        "int8" => Prim::I8,
        "uint16" => Prim::U16,
        "int16" => Prim::I16,
        "uint32" => Prim::U32,
        "int32" => Prim::I32,
        "uint64" => Prim::U64,
        "int64" => Prim::I64,
        "float32" => Prim::F32,
        "float64" => Prim::F64,
        "string" => Prim::Str,
        _ => return None,
    })
}

fn parse_fields(text: &str, section: &str) -> Result<Vec<FieldDef>, String> {
    let mut fields = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut parts = line.splitn(2, char::is_whitespace);
        let ty = parts.next().unwrap_or("");
        let rest = parts.next().unwrap_or("").trim();
        if rest.is_empty() {
            return Err(format!(
                "{section} line {}: `{line}` has no field name",
                n + 1
            ));
        }
        let name_end = rest
            .find(|c: char| c.is_whitespace() || c == '=')
            .unwrap_or(rest.len());
        let name = &rest[..name_end];
        let after = rest[name_end..].trim_start();
        if after.starts_with('=') {
            continue; // a constant
        }
        let (base, arity) = match ty.find('[') {
            Some(open) => {
                let inner = ty[open + 1..]
                    .strip_suffix(']')
                    .ok_or_else(|| format!("{section} line {}: bad array type `{ty}`", n + 1))?;
                let arity = if inner.is_empty() || inner.starts_with("<=") {
                    Arity::Sequence
                } else {
                    Arity::Fixed(inner.parse().map_err(|_| {
                        format!("{section} line {}: bad array size in `{ty}`", n + 1)
                    })?)
                };
                (&ty[..open], arity)
            }
            None => (ty, Arity::One),
        };
        // `string<=10`: a bounded string.
        let base = base.split("<=").next().unwrap_or(base);
        if base == "wstring" {
            return Err(format!(
                "{section} line {}: wstring is not supported",
                n + 1
            ));
        }
        let base = match prim(base) {
            Some(p) => Base::Prim(p),
            None => Base::Named(base.to_string()),
        };
        fields.push(FieldDef {
            name: name.to_string(),
            base,
            arity,
        });
    }
    Ok(fields)
}

impl Ros2Schema {
    /// Parses schema text (the MCAP schema record's data) for the schema `name`.
    pub fn parse(name: &str, text: &str) -> Result<Ros2Schema, String> {
        let root = normalise(name);
        let mut types = HashMap::new();
        let mut sections = Vec::new();
        let mut current_name = root.clone();
        let mut current = String::new();
        for line in text.lines() {
            let t = line.trim();
            if t.len() >= 3 && t.chars().all(|c| c == '=') {
                sections.push((current_name.clone(), std::mem::take(&mut current)));
                current_name = String::new();
                continue;
            }
            if current_name.is_empty() {
                if let Some(n) = t.strip_prefix("MSG:") {
                    current_name = normalise(n.trim());
                    continue;
                }
                if t.is_empty() {
                    continue;
                }
                return Err(format!(
                    "a section after `====` must start with `MSG: pkg/Type`, found `{t}`"
                ));
            }
            current.push_str(line);
            current.push('\n');
        }
        if !current_name.is_empty() {
            sections.push((current_name, current));
        }
        for (name, body) in sections {
            let fields = parse_fields(&body, &name)?;
            types.insert(name, fields);
        }
        let builtin = |n: &str| FieldDef {
            name: n.to_string(),
            base: Base::Prim(if n == "sec" { Prim::I32 } else { Prim::U32 }),
            arity: Arity::One,
        };
        for t in ["builtin_interfaces/Time", "builtin_interfaces/Duration"] {
            types
                .entry(t.to_string())
                .or_insert_with(|| vec![builtin("sec"), builtin("nanosec")]);
        }
        let schema = Ros2Schema { root, types };
        schema.check()?;
        Ok(schema)
    }

    fn resolve(&self, name: &str, within: &str) -> Option<&str> {
        let n = normalise(name);
        if let Some((k, _)) = self.types.get_key_value(&n) {
            return Some(k);
        }
        if !n.contains('/') {
            if let Some(pkg) = package_of(within) {
                let full = format!("{pkg}/{n}");
                if let Some((k, _)) = self.types.get_key_value(&full) {
                    return Some(k);
                }
            }
            if n == "Header"
                && let Some((k, _)) = self.types.get_key_value("std_msgs/Header")
            {
                return Some(k);
            }
            // A unique type with that short name.
            let mut found = self
                .types
                .keys()
                .filter(|k| k.rsplit('/').next() == Some(&n));
            if let (Some(k), None) = (found.next(), found.next()) {
                return Some(k);
            }
        }
        None
    }

    fn check(&self) -> Result<(), String> {
        for (ty, fields) in &self.types {
            for f in fields {
                if let Base::Named(n) = &f.base
                    && self.resolve(n, ty).is_none()
                {
                    return Err(format!(
                        "type `{n}` of field `{}` in `{ty}` is not defined in the schema text",
                        f.name
                    ));
                }
            }
        }
        // Recursion would not terminate: refuse a type that contains itself.
        fn visit<'a>(
            s: &'a Ros2Schema,
            ty: &'a str,
            stack: &mut Vec<&'a str>,
        ) -> Result<(), String> {
            if stack.contains(&ty) {
                return Err(format!("type `{ty}` contains itself"));
            }
            stack.push(ty);
            for f in &s.types[ty] {
                if let Base::Named(n) = &f.base {
                    let r = s.resolve(n, ty).expect("checked above");
                    visit(s, r, stack)?;
                }
            }
            stack.pop();
            Ok(())
        }
        if !self.types.contains_key(&self.root) {
            return Err(format!("the schema text does not define `{}`", self.root));
        }
        visit(self, &self.root, &mut Vec::new())
    }

    /// Decodes one CDR message.
    pub fn decode(&self, data: &[u8]) -> Result<Value, CdrError> {
        let mut cur = Cursor::new(data)?;
        self.decode_struct(&self.root, &mut cur)
    }

    fn decode_struct(&self, ty: &str, cur: &mut Cursor) -> Result<Value, CdrError> {
        let fields = &self.types[ty];
        let mut out = Vec::with_capacity(fields.len());
        for f in fields {
            let v = match f.arity {
                Arity::One => self.decode_one(&f.base, ty, &f.name, cur)?,
                Arity::Fixed(n) => self.decode_many(&f.base, ty, &f.name, n, cur)?,
                Arity::Sequence => {
                    let n = cur.u32(&f.name)? as usize;
                    // Every element takes at least one byte: a count past the end is damage.
                    if n > cur.remaining() {
                        return Err(CdrError::Truncated {
                            field: f.name.clone(),
                            len: data_len(cur),
                            need: n - cur.remaining(),
                        });
                    }
                    self.decode_many(&f.base, ty, &f.name, n, cur)?
                }
            };
            out.push((f.name.clone(), v));
        }
        Ok(Value::Struct(out))
    }

    fn decode_many(
        &self,
        base: &Base,
        within: &str,
        field: &str,
        n: usize,
        cur: &mut Cursor,
    ) -> Result<Value, CdrError> {
        let mut items = Vec::with_capacity(n.min(cur.remaining() + 1));
        for _ in 0..n {
            items.push(self.decode_one(base, within, field, cur)?);
        }
        Ok(Value::Array(items))
    }

    fn decode_one(
        &self,
        base: &Base,
        within: &str,
        field: &str,
        cur: &mut Cursor,
    ) -> Result<Value, CdrError> {
        let p = match base {
            Base::Named(n) => {
                let ty = self.resolve(n, within).expect("checked at parse");
                return self.decode_struct(ty, cur);
            }
            Base::Prim(p) => p,
        };
        let size = match p {
            Prim::Bool | Prim::U8 | Prim::I8 => 1,
            Prim::U16 | Prim::I16 => 2,
            Prim::U32 | Prim::I32 | Prim::F32 => 4,
            Prim::U64 | Prim::I64 | Prim::F64 => 8,
            Prim::Str => {
                let len = cur.u32(field)? as usize;
                let bytes = cur.take(len, field)?;
                let bytes = bytes.strip_suffix(&[0]).unwrap_or(bytes);
                return Ok(Value::String(String::from_utf8_lossy(bytes).into_owned()));
            }
        };
        cur.align(size);
        let b = cur.take(size, field)?;
        let arr8 = |b: &[u8]| {
            let mut a = [0u8; 8];
            a[..b.len()].copy_from_slice(b);
            a
        };
        Ok(match p {
            Prim::Bool => Value::Bool(b[0] != 0),
            Prim::U8 => Value::Number(f64::from(b[0])),
            Prim::I8 => Value::Number(f64::from(b[0] as i8)),
            Prim::U16 => Value::Number(f64::from(u16::from_le_bytes([b[0], b[1]]))),
            Prim::I16 => Value::Number(f64::from(i16::from_le_bytes([b[0], b[1]]))),
            Prim::U32 => Value::Number(f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))),
            Prim::I32 => Value::Number(f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]]))),
            Prim::F32 => Value::Number(f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))),
            Prim::U64 => Value::Number(u64::from_le_bytes(arr8(b)) as f64),
            Prim::I64 => Value::Number(i64::from_le_bytes(arr8(b)) as f64),
            Prim::F64 => Value::Number(f64::from_le_bytes(arr8(b))),
            Prim::Str => unreachable!("handled above"),
        })
    }
}

fn data_len(cur: &Cursor) -> usize {
    cur.remaining()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::cdr::CDR_LE_HEADER;

    fn body(parts: &[&[u8]]) -> Vec<u8> {
        let mut v = CDR_LE_HEADER.to_vec();
        for p in parts {
            v.extend_from_slice(p);
        }
        v
    }

    #[test]
    fn paths() {
        assert_eq!(
            parse_path("accel.z").unwrap(),
            vec![PathStep::Field("accel".into()), PathStep::Field("z".into())]
        );
        assert_eq!(
            parse_path("values[3]").unwrap(),
            vec![PathStep::Field("values".into()), PathStep::Index(3)]
        );
        assert!(parse_path("a[").is_err());
        assert!(parse_path("a..b").is_err());
        assert!(parse_path("").is_err());
    }

    #[test]
    fn nested_types_arrays_and_strings() {
        let text = "\
# a sensor sample
std_msgs/Header header
uint8 FLAG=1
Vec3 accel
float32[2] pair
float64[] values
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: my_pkg/Vec3
float64 x
float64 y
float64 z
";
        let s = Ros2Schema::parse("my_pkg/msg/Sample", text).unwrap();
        let parts: Vec<Vec<u8>> = vec![
            5i32.to_le_bytes().to_vec(),   // sec
            7u32.to_le_bytes().to_vec(),   // nanosec
            4u32.to_le_bytes().to_vec(),   // frame_id length incl. NUL
            b"imu\0".to_vec(),             // ends at 16
            1.5f64.to_le_bytes().to_vec(), // x at 16
            2.5f64.to_le_bytes().to_vec(),
            3.5f64.to_le_bytes().to_vec(), // ends at 40
            0.25f32.to_le_bytes().to_vec(),
            0.5f32.to_le_bytes().to_vec(), // ends at 48
            2u32.to_le_bytes().to_vec(),   // ends at 52
            vec![0; 4],                    // pad to 56
            10.0f64.to_le_bytes().to_vec(),
            20.0f64.to_le_bytes().to_vec(),
        ];
        let refs: Vec<&[u8]> = parts.iter().map(|p| p.as_slice()).collect();
        let v = s.decode(&body(&refs)).unwrap();
        let get = |p: &str| v.get(&parse_path(p).unwrap()).cloned();
        assert_eq!(get("accel.z"), Ok(Value::Number(3.5)));
        assert_eq!(get("values[1]"), Ok(Value::Number(20.0)));
        assert_eq!(get("pair[0]"), Ok(Value::Number(0.25)));
        assert_eq!(get("header.stamp.sec"), Ok(Value::Number(5.0)));
        assert_eq!(get("header.frame_id"), Ok(Value::String("imu".into())));
        let e = get("accel.w").unwrap_err();
        assert!(e.contains("no field `w` in `accel`"), "{e}");
        let e = get("values[9]").unwrap_err();
        assert!(e.contains("out of range"), "{e}");
    }

    #[test]
    fn undefined_type_and_damage_are_errors() {
        assert!(Ros2Schema::parse("p/A", "Missing m\n").is_err());
        let s = Ros2Schema::parse("p/A", "float64[] v\n").unwrap();
        let mut msg = body(&[&u32::MAX.to_le_bytes()]);
        assert!(s.decode(&msg).is_err());
        msg.truncate(2);
        assert!(s.decode(&msg).is_err());
    }
}
