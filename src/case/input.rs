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

/// The full path of a type error that serde reports against a parent only.
///
/// Inside internally tagged enums (`loading`, `geometry`, `heterogeneity`, ...)
/// and untagged ones, serde buffers the value before it knows the variant, so
/// `serde_path_to_error` can name the enum's field (`loading`) but not the
/// field within it. This finds it by probing the JSON: below `path`, the key of
/// an object whose removal makes the error `message` go away (the first bad
/// value is what serde stops at: removing an innocent key leaves the same
/// error), and the element of an array that, replaced by one of its
/// siblings, makes it go away; repeated while the culprit is itself an object
/// or array. Returns the path extended by what it found (`loading.v0`,
/// `geometry.size[1]`), or `path` unchanged.
pub(super) fn locate_field<T: serde::de::DeserializeOwned>(
    root: &serde_json::Value,
    path: &serde_path_to_error::Path,
    message: &str,
) -> String {
    use serde_path_to_error::Segment;
    // The error names its own field already, or comes from the tag.
    if ["missing field", "unknown field", "unknown variant"]
        .iter()
        .any(|m| message.starts_with(m))
    {
        return path.to_string();
    }
    let mut pointer = String::new();
    for s in path.iter() {
        match s {
            Segment::Map { key } => {
                pointer += &format!("/{}", key.replace('~', "~0").replace('/', "~1"))
            }
            Segment::Seq { index } => pointer += &format!("/{index}"),
            Segment::Enum { .. } | Segment::Unknown => return path.to_string(),
        }
    }
    let mut shown = if pointer.is_empty() {
        String::new()
    } else {
        path.to_string()
    };
    // The error persists in `probe` (same message from the whole case).
    let persists = |probe: serde_json::Value| {
        serde_json::from_value::<T>(probe).is_err_and(|e| e.to_string() == message)
    };
    while let Some(node) = root.pointer(&pointer) {
        let found = match node {
            serde_json::Value::Object(map) => {
                // Tags last: removing one is an error of its own.
                let mut keys = map
                    .keys()
                    .filter(|k| !matches!(k.as_str(), "kind" | "shape"))
                    .chain(
                        map.keys()
                            .filter(|k| matches!(k.as_str(), "kind" | "shape")),
                    );
                keys.find(|k| {
                    let mut probe = root.clone();
                    if let Some(serde_json::Value::Object(m)) = probe.pointer_mut(&pointer) {
                        m.remove(k.as_str());
                    }
                    !persists(probe)
                })
                .cloned()
                .map(|k| {
                    let seg = format!("/{}", k.replace('~', "~0").replace('/', "~1"));
                    let name = if shown.is_empty() { k } else { format!(".{k}") };
                    (seg, name)
                })
            }
            serde_json::Value::Array(items) if items.len() <= 64 => (0..items.len())
                .find(|&i| {
                    (0..items.len()).filter(|&j| j != i).any(|j| {
                        let mut probe = root.clone();
                        if let Some(serde_json::Value::Array(a)) = probe.pointer_mut(&pointer) {
                            a[i] = a[j].clone();
                        }
                        !persists(probe)
                    })
                })
                .map(|i| (format!("/{i}"), format!("[{i}]"))),
            _ => None,
        };
        match found {
            Some((seg, name)) => {
                pointer += &seg;
                shown += &name;
            }
            None => break,
        }
    }
    if shown.is_empty() {
        path.to_string()
    } else {
        shown
    }
}
