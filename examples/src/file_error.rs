//! Why a scenario or gains file was rejected ([`FileError`]), and the reading of a file's JSON
//! into its serde types with the JSON path of a bad field ([`from_json`]).

use serde::de::DeserializeOwned;
use serde_json::Value;
use std::fmt;

/// Why a scenario or gains file was rejected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FileError {
    /// The file could not be read.
    Io {
        /// The path.
        path: String,
        /// The system's message.
        message: String,
    },
    /// Not valid JSON (serde_json's message).
    Json {
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A field that is unknown, missing, of the wrong type or out of range.
    Field {
        /// JSON path, e.g. `plant.actuator.tau` or `law9.eta`.
        field: String,
        /// The value given (JSON), or `(missing)`.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FileError::Io { path, message } => write!(f, "cannot read {path}: {message}"),
            FileError::Json {
                line,
                column,
                message,
            } => write!(
                f,
                "malformed JSON at line {line}, column {column}: {message}"
            ),
            FileError::Field { field, value, rule } => {
                write!(f, "invalid `{field}` = {value}: must be {rule}")
            }
        }
    }
}

impl std::error::Error for FileError {}

impl FileError {
    /// A [`FileError::Field`].
    pub fn field(
        field: impl Into<String>,
        value: impl Into<String>,
        rule: impl Into<String>,
    ) -> Self {
        FileError::Field {
            field: field.into(),
            value: value.into(),
            rule: rule.into(),
        }
    }
    /// A [`FileError::Field`] at `field` from a validator's error (its value and rule).
    pub fn param(field: impl Into<String>, e: asmc_core::ParamError) -> Self {
        FileError::field(field, e.value, e.allowed)
    }
    /// A [`FileError::Json`] from serde_json's syntax error.
    pub fn json(e: serde_json::Error) -> Self {
        let message = e.to_string();
        let suffix = format!(" at line {} column {}", e.line(), e.column());
        FileError::Json {
            line: e.line(),
            column: e.column(),
            message: message
                .strip_suffix(&suffix)
                .unwrap_or(&message)
                .to_string(),
        }
    }
}

/// Parses `json` (syntax errors: [`FileError::Json`] with line and column), then reads it as a
/// `T`: a field that is unknown (`deny_unknown_fields`), missing or of the wrong type is a
/// [`FileError::Field`] with its JSON path, the value given and the rule.
/// The top level must be an object (`what` says of what).
pub fn from_json<T: DeserializeOwned>(json: &str, what: &str) -> Result<T, FileError> {
    let v: Value = serde_json::from_str(json).map_err(FileError::json)?;
    if !v.is_object() {
        return Err(FileError::field(
            "(top level)",
            show(&v),
            format!("an object {what}"),
        ));
    }
    serde_path_to_error::deserialize(&v).map_err(|e| field_error(&v, &e))
}

/// Reads a struct from a JSON object only (serde's derive also takes an array of the fields
/// in order, which a file format should not): `#[serde(deserialize_with = "object")]`. The
/// fields are read through the same deserializer, so their errors keep their JSON paths.
pub fn object<'de, D, T>(d: D) -> Result<T, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    struct ObjectOnly<T>(std::marker::PhantomData<T>);
    impl<'de, T: serde::Deserialize<'de>> serde::de::Visitor<'de> for ObjectOnly<T> {
        type Value = T;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("an object")
        }
        fn visit_map<M: serde::de::MapAccess<'de>>(self, map: M) -> Result<T, M::Error> {
            T::deserialize(serde::de::value::MapAccessDeserializer::new(map))
        }
    }
    d.deserialize_map(ObjectOnly(std::marker::PhantomData))
}

/// A value for an error message: compact JSON, cut at 60 characters.
pub fn show(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 60 {
        format!("{}…", s.chars().take(60).collect::<String>())
    } else {
        s
    }
}

/// `path.key`, or `key` at the top level.
pub fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The names in backticks after `expected` in a serde message (`` expected one of `a`, `b` ``).
fn expected_names(message: &str) -> Vec<&str> {
    let tail = message.split_once("expected").map_or("", |(_, t)| t);
    tail.split('`').skip(1).step_by(2).collect()
}

/// serde's "expected ..." in the words of the file format.
fn rule_of_expected(expected: &str) -> String {
    let expected = expected.trim();
    if let Some(n) = expected.strip_prefix("an array of length ") {
        return format!("an array of {n} numbers");
    }
    match expected {
        "f64" | "f32" | "u64" | "i64" | "usize" => "a number".into(),
        "a boolean" => "true or false".into(),
        "a map" => "an object".into(),
        s if s.starts_with("struct ") => "an object".into(),
        s => s.to_string(),
    }
}

/// The [`FileError::Field`] of a serde error at a JSON path of `root`.
fn field_error(root: &Value, e: &serde_path_to_error::Error<serde_json::Error>) -> FileError {
    use serde_path_to_error::Segment;
    let mut path = String::new();
    let mut parent = String::new();
    let mut at = Some(root);
    for seg in e.path().iter() {
        parent.clone_from(&path);
        match seg {
            Segment::Seq { index } => {
                path = format!("{path}[{index}]");
                at = at.and_then(|v| v.get(index));
            }
            Segment::Map { key } | Segment::Enum { variant: key } => {
                path = join(&path, key);
                at = at.and_then(|v| v.get(key));
            }
            Segment::Unknown => path = join(&path, "?"),
        }
    }
    let message = e.inner().to_string();
    let value = at.map_or_else(|| "(missing)".to_string(), show);
    if let Some(rest) = message.strip_prefix("missing field `") {
        let name = rest.split('`').next().unwrap_or(rest);
        return FileError::field(join(&path, name), "(missing)", "given");
    }
    if message.starts_with("unknown field `") {
        let whose = if parent.is_empty() {
            "a top-level field".to_string()
        } else {
            format!("a field of `{parent}`")
        };
        let names = expected_names(&message).join(", ");
        return FileError::field(path, value, format!("{whose}: one of {names}"));
    }
    if let Some(rest) = message.strip_prefix("unknown variant `") {
        let variant = rest.split('`').next().unwrap_or(rest);
        let rule = format!("one of {}", expected_names(&message).join(", "));
        // An externally tagged variant `{"Name": {...}}`: the path names the variant's key.
        return match at.and_then(|v| v.get(variant)) {
            Some(inner) => FileError::field(join(&path, variant), show(inner), rule),
            None => FileError::field(path, value, rule),
        };
    }
    let rule = match message.rsplit_once(", expected ") {
        Some((_, expected)) => rule_of_expected(expected),
        None => message.clone(),
    };
    let field = if path.is_empty() {
        "(top level)".to_string()
    } else {
        path
    };
    FileError::field(field, value, rule)
}
