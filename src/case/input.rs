//! The case text before it is deserialized: the context of a JSON syntax
//! error, and the `--set PATH=VALUE` overrides applied to the JSON value.

use super::CaseError;

/// Apply one `--set PATH=VALUE` override to the case JSON. `PATH` is dotted
/// (`loading.v0`, `geometry.size.1`); `VALUE` is parsed as JSON, else taken as a
/// string.
pub fn apply_set(root: &mut serde_json::Value, arg: &str) -> Result<(), CaseError> {
    let err = |m: &str| CaseError::Set {
        arg: arg.to_string(),
        message: m.to_string(),
    };
    let (path, raw) = arg
        .split_once('=')
        .ok_or_else(|| err("expected PATH=VALUE, e.g. loading.v0=0.15"))?;
    if path.is_empty() {
        return Err(err("empty PATH"));
    }
    // JSON has no NaN or infinity; catch them here rather than as a string.
    if raw.trim().parse::<f64>().is_ok_and(|x| !x.is_finite()) {
        return Err(err(&format!(
            "'{raw}' is not a finite number; allowed: finite numbers, e.g. {path}=1.5e-3"
        )));
    }
    let value: serde_json::Value =
        serde_json::from_str(raw).unwrap_or_else(|_| serde_json::Value::String(raw.to_string()));
    let mut node = root;
    let parts: Vec<&str> = path.split('.').collect();
    for (k, part) in parts.iter().enumerate() {
        let last = k + 1 == parts.len();
        node = match node {
            serde_json::Value::Object(map) => {
                if last {
                    map.insert(part.to_string(), value);
                    return Ok(());
                }
                map.entry(part.to_string())
                    .or_insert_with(|| serde_json::Value::Object(Default::default()))
            }
            serde_json::Value::Array(items) => {
                let i: usize = part
                    .parse()
                    .map_err(|_| err(&format!("'{part}' is not an array index")))?;
                let len = items.len();
                let slot = items
                    .get_mut(i)
                    .ok_or_else(|| err(&format!("index {i} out of range (length {len})")))?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => {
                return Err(err(&format!(
                    "'{part}' is inside a value that is not an object"
                )))
            }
        };
    }
    Ok(())
}

/// The text just before a JSON syntax error, so a message such as "number out
/// of range" (e.g. `1e999`, which is not a finite f64) shows the field it is in:
/// ` near '"spacing": 1e999'`.
pub(crate) fn json_context(text: &str, e: &serde_json::Error) -> String {
    let Some(line) = text.lines().nth(e.line().saturating_sub(1)) else {
        return String::new();
    };
    let chars: Vec<char> = line.chars().collect();
    let end = e.column().min(chars.len());
    let start = end.saturating_sub(40);
    let near: String = chars[start..end].iter().collect();
    let near = near.trim();
    if near.is_empty() {
        String::new()
    } else {
        let note = if e.to_string().contains("number out of range") {
            "; allowed: finite numbers within ±1.7e308"
        } else {
            ""
        };
        format!(" near '{near}'{note}")
    }
}
