//! Sweep keys into the bridge and vehicle files: `bridge.<path>` and `vehicle.<path>`, where
//! `<path>` is any field path of the file ([`FieldPath`]: `sections.deck.second_moment_z_m4`,
//! `arch_bridge.pier_heights_m[0]`, `aerodynamics.coefficients.roll`), each value set in the
//! file's text (its comments kept) and the file validated whole, as the run will read it
//! (`Bridge::from_source`, `Truck::from_source`). A key ending in `:scale`
//! (`vehicle.aerodynamics.coefficients.roll:scale`) multiplies every number at the path (a
//! value, or an array's every element) by the axis value: one factor for a whole curve. A path
//! may select several elements (`arch_bridge.pier_heights_m[0,1,4,5]:scale`): each is set or
//! scaled alike.
//!
//! A `vehicle.` key applies to every vehicle of the fleet. The run's `run.toml` embeds the texts
//! so set: a run whose values are the file's is not the same text, but a pipeline that sweeps no
//! file key embeds the files unchanged (its run ids do not move).

use toml_edit::DocumentMut;

use crate::config::{ConfigError, FieldPath, SourceFile, field_path::edit_value};

/// The key suffix of a multiplying axis.
pub const SCALE_SUFFIX: &str = ":scale";

/// The file a key reaches into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputFile {
    /// The pipeline's bridge file.
    Bridge,
    /// Every vehicle file of the pipeline.
    Vehicle,
}

impl InputFile {
    /// The key prefix (`bridge`, `vehicle`).
    pub fn prefix(self) -> &'static str {
        match self {
            InputFile::Bridge => "bridge",
            InputFile::Vehicle => "vehicle",
        }
    }
}

/// A sweep key into a file.
#[derive(Clone, Debug, PartialEq)]
pub struct FileKey {
    /// The file.
    pub file: InputFile,
    /// The field in it.
    pub path: FieldPath,
    /// Whether the axis value multiplies the file's numbers (`:scale`) instead of replacing.
    pub scale: bool,
}

impl FileKey {
    /// The key's file and path; `None` for a key that reaches into no file.
    pub fn parse(key: &str) -> Option<Result<FileKey, String>> {
        let (prefix, rest) = key.split_once('.')?;
        let file = [InputFile::Bridge, InputFile::Vehicle]
            .into_iter()
            .find(|f| f.prefix() == prefix)?;
        let (rest, scale) = match rest.strip_suffix(SCALE_SUFFIX) {
            Some(r) => (r, true),
            None => (rest, false),
        };
        Some(
            FieldPath::parse(rest)
                .map(|path| FileKey { file, path, scale })
                .map_err(|m| format!("a path into the {prefix} file: {m}")),
        )
    }
}

/// Sets `path` of a settings table (`[wind]`, `[road]`, `[simulation]`) to `value`: a dotted
/// path (intermediate tables created), or a field path with array elements
/// (`coherence.u[0]`), or either with `:scale` (every number at the path multiplied by the
/// factor), the last two on the table's TOML text through [`FieldPath`].
pub fn set_setting(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), String> {
    let (rest, scale) = match path.strip_suffix(SCALE_SUFFIX) {
        Some(rest) => (rest, true),
        None => (path, false),
    };
    if !scale && !rest.contains('[') {
        return crate::pipeline::spec::keys::set_dotted(table, path, value);
    }
    let field = FieldPath::parse(rest)?;
    let text =
        toml::to_string(&*table).map_err(|e| format!("the settings do not serialise: {e}"))?;
    let mut doc: DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| format!("the settings are not TOML: {e}"))?;
    edit(&mut doc, &field, scale, &value)?;
    *table = toml::from_str(&doc.to_string()).map_err(|e| format!("`{path}`: {e}"))?;
    Ok(())
}

/// Sets (or with `scale` multiplies) the value at `path`.
fn edit(
    doc: &mut DocumentMut,
    path: &FieldPath,
    scale: bool,
    value: &toml::Value,
) -> Result<(), String> {
    if scale {
        self::scale(doc, path, value)
    } else {
        path.set(doc, edit_value(value))
    }
}

/// `text` with each key's value set (or scaled). The errors say which key and value.
pub fn apply(text: &str, edits: &[(&FileKey, &toml::Value)]) -> Result<String, String> {
    if edits.is_empty() {
        return Ok(text.to_string());
    }
    let mut doc: DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| format!("the file is not TOML: {e}"))?;
    for (key, value) in edits {
        edit(&mut doc, &key.path, key.scale, value)?;
    }
    Ok(doc.to_string())
}

/// Multiplies every number at `path` by `factor` (finite, > 0).
fn scale(doc: &mut DocumentMut, path: &FieldPath, factor: &toml::Value) -> Result<(), String> {
    let factor = match factor {
        toml::Value::Float(x) => *x,
        toml::Value::Integer(i) => *i as f64,
        other => return Err(format!("{other}: a scale is a number")),
    };
    if !(factor.is_finite() && factor > 0.0) {
        return Err(format!("scale {factor}: expected a finite factor > 0"));
    }
    if path.is_selection() {
        return path
            .expand()
            .iter()
            .try_for_each(|p| self::scale(doc, p, &toml::Value::Float(factor)));
    }
    let Some(value) = path.get(doc).and_then(|i| i.as_value()) else {
        return Err(format!(
            "`{path}` holds no value in the file to scale (a number or an array of numbers)"
        ));
    };
    let scaled = scaled(value, factor).map_err(|m| format!("`{path}`: {m}"))?;
    path.set(doc, scaled)
}

fn scaled(value: &toml_edit::Value, factor: f64) -> Result<toml_edit::Value, String> {
    use toml_edit::Value;
    let mut out = match value {
        Value::Float(x) => Value::from(x.value() * factor),
        Value::Array(a) => Value::Array(
            a.iter()
                .map(|v| scaled(v, factor))
                .collect::<Result<_, _>>()?,
        ),
        Value::Integer(i) => {
            return Err(format!(
                "holds the integer {}: a scale applies to real numbers",
                i.value()
            ));
        }
        other => return Err(format!("holds {other}: a scale applies to numbers")),
    };
    *out.decor_mut() = value.decor().clone();
    Ok(out)
}

/// The top-level table of a data file that a run does not read: the study's declarations.
pub const DECLARATIONS_TABLE: &str = "uncertainty";

/// The top-level tables a run does not read: the declarations and what is known of the site
/// (`[site_facts]`, checked when the file is read whole, and by `wvbi calibrate`).
pub const STUDY_TABLES: [&str; 2] = [DECLARATIONS_TABLE, "site_facts"];

/// The text a run embeds of a data file: the file without its `[uncertainty]` declarations and
/// `[site_facts]`, which describe the study, not the run (so editing them moves no run id), byte
/// for byte the rest of the file.
pub fn run_text(text: &str) -> String {
    if !STUDY_TABLES.iter().any(|t| text.contains(t)) {
        return text.to_string();
    }
    let Ok(mut doc) = text.parse::<DocumentMut>() else {
        return text.to_string();
    };
    let removed = STUDY_TABLES
        .iter()
        .filter(|t| doc.remove(t).is_some())
        .count();
    if removed == 0 {
        return text.to_string();
    }
    doc.to_string()
}

/// The bridge file's field the pipeline's `sensors` replaces.
pub const SENSORS_PATH: &str = "deck.sensors";

/// Why the pipeline's `sensors` cannot stand in the bridge: at one of its own fields (the
/// path below `sensors`, e.g. `[1].x_m`, empty for the whole array), or elsewhere in the bridge.
#[derive(Debug)]
pub enum SensorsError {
    /// A sensor's own field is wrong: `field` below the pipeline's `sensors`, the message
    /// naming the bridge it was checked with.
    Own { field: String, message: String },
    /// The bridge with these sensors fails elsewhere (its whole error text).
    Bridge(String),
}

/// The bridge text `text` (shown as `shown`) with its `[deck] sensors` replaced by `sensors`
/// (the pipeline's `sensors`, an array of the bridge format's sensor tables), validated whole.
/// An error in a sensor's field is told by its place in the pipeline's `sensors`, so that the
/// pipeline's error points into the pipeline file, not into the rewritten bridge text.
pub fn with_sensors(
    text: &str,
    shown: &str,
    sensors: &toml::Value,
) -> Result<String, SensorsError> {
    let key = FileKey {
        file: InputFile::Bridge,
        path: FieldPath::parse(SENSORS_PATH).expect("a field path"),
        scale: false,
    };
    let text = apply(text, &[(&key, sensors)])
        .map_err(|m| SensorsError::Bridge(format!("{shown}: {m}")))?;
    let source = SourceFile::from_text(shown, text.clone());
    let below = |field: &str| {
        (field.strip_prefix(SENSORS_PATH))
            .filter(|rest| rest.is_empty() || rest.starts_with(['[', '.']))
            .map(str::to_string)
    };
    match crate::model::Bridge::from_source(&source) {
        Ok(_) => Ok(text),
        Err(ConfigError::Field { field, message, .. }) if below(&field).is_some() => {
            Err(SensorsError::Own {
                field: below(&field).expect("checked"),
                message: format!("{message} (checked with the bridge {shown})"),
            })
        }
        Err(e) => Err(SensorsError::Bridge(crate::error_text(&e))),
    }
}

/// Validates a file's text as the run reads it; the error names the file as `shown`.
pub fn check(file: InputFile, shown: &str, text: String) -> Result<(), String> {
    let source = SourceFile::from_text(shown, text);
    let result = match file {
        InputFile::Bridge => crate::model::Bridge::from_source(&source).map(drop),
        InputFile::Vehicle => crate::vehicle::Truck::from_source(&source).map(drop),
    };
    result.map_err(|e| crate::error_text(&e))
}

#[cfg(test)]
mod tests {
    use super::*;

    const VEHICLE: &str = include_str!("../../../data/vehicles/high_sided_truck.toml");

    fn key(k: &str) -> FileKey {
        FileKey::parse(k).expect("a file key").expect("parses")
    }

    #[test]
    fn keys_name_their_file_path_and_mode() {
        let k = key("bridge.arch_bridge.pier_heights_m[0]");
        assert_eq!(k.file, InputFile::Bridge);
        assert_eq!(k.path.to_string(), "arch_bridge.pier_heights_m[0]");
        assert!(!k.scale);
        let k = key("vehicle.aerodynamics.coefficients.roll:scale");
        assert_eq!(k.file, InputFile::Vehicle);
        assert!(k.scale);
        assert!(FileKey::parse("road.spectrum.class").is_none());
        assert!(FileKey::parse("vehicle").is_none());
        assert!(FileKey::parse("bridge.sections..deck").unwrap().is_err());
    }

    #[test]
    fn a_scale_of_a_selection_multiplies_only_the_listed_elements() {
        let k = key("bridge.arch_bridge.pier_heights_m[0,1,4,5]:scale");
        assert_eq!(k.path.to_string(), "arch_bridge.pier_heights_m[0,1,4,5]");
        let text = "[arch_bridge]\npier_heights_m = [7.0, 12.0, 16.0, 16.0, 12.0, 7.0] # ASSUMED\n";
        let out = apply(text, &[(&k, &toml::Value::Float(1.5))]).unwrap();
        assert_eq!(
            out,
            "[arch_bridge]\npier_heights_m = [10.5, 18.0, 16.0, 16.0, 18.0, 10.5] # ASSUMED\n"
        );
    }

    #[test]
    fn a_scale_multiplies_every_element_and_keeps_the_layout() {
        let k = key("vehicle.aerodynamics.coefficients.roll:scale");
        let text = apply(VEHICLE, &[(&k, &toml::Value::Float(0.5))]).unwrap();
        let doc: DocumentMut = text.parse().unwrap();
        let roll = |d: &DocumentMut, i: usize| {
            FieldPath::parse(&format!("aerodynamics.coefficients.roll[{i}]"))
                .unwrap()
                .number(d)
                .unwrap()
        };
        let original: DocumentMut = VEHICLE.parse().unwrap();
        for i in 0..10 {
            assert_eq!(roll(&doc, i), 0.5 * roll(&original, i));
        }
        // Only the scaled line changed.
        let changed: Vec<_> = VEHICLE
            .lines()
            .zip(text.lines())
            .filter(|(a, b)| a != b)
            .collect();
        assert_eq!(changed.len(), 1, "{changed:?}");
        assert!(changed[0].0.starts_with("roll"));
        check(InputFile::Vehicle, "truck.toml", text).unwrap();
    }

    #[test]
    fn bad_values_are_refused_naming_the_path() {
        let mass = key("vehicle.body.mass_kg");
        let text = apply(VEHICLE, &[(&mass, &toml::Value::Float(-1.0))]).unwrap();
        let e = check(InputFile::Vehicle, "truck.toml", text).unwrap_err();
        assert!(
            e.contains("truck.toml") && e.contains("body.mass_kg"),
            "{e}"
        );
        let typo = key("vehicle.body.mas_kg");
        let text = apply(VEHICLE, &[(&typo, &toml::Value::Float(1.0))]).unwrap();
        let e = check(InputFile::Vehicle, "truck.toml", text).unwrap_err();
        assert!(e.contains("mas_kg"), "{e}");
        let e = apply(
            VEHICLE,
            &[(&key("vehicle.nothing.here"), &toml::Value::Float(1.0))],
        )
        .unwrap_err();
        assert!(e.contains("names no field"), "{e}");
        let e = apply(
            VEHICLE,
            &[(&key("vehicle.body.mass_kg:scale"), &toml::Value::Float(0.0))],
        )
        .unwrap_err();
        assert!(e.contains("factor > 0"), "{e}");
        let e = apply(
            VEHICLE,
            &[(&key("vehicle.name:scale"), &toml::Value::Float(2.0))],
        )
        .unwrap_err();
        assert!(e.contains("applies to numbers"), "{e}");
    }
}
