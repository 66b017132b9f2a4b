//! The one JSON shape every subcommand prints with `--json` (docs/json.md): an object with
//! `"format": 1`, keys in sorted order, absent values `null`, and every `bindings` a map from
//! a role (without `?`) to a piece, numbers as numbers.

use serde_json::{Map, Value};

/// The version of the JSON shapes in docs/json.md.
pub const FORMAT: u64 = 1;

/// Print `v` (an object) with `"format": 1`, its bindings normalized.
pub fn print(v: Value) {
    println!("{}", serde_json::to_string_pretty(&finish(v)).unwrap_or_default());
}

/// `v` with `"format": 1` and normalized bindings.
pub fn finish(v: Value) -> Value {
    let mut v = normalize(v);
    if let Value::Object(m) = &mut v {
        m.insert("format".into(), Value::from(FORMAT));
    }
    v
}

/// A role's name without its `?`.
pub fn role(r: &str) -> String {
    r.strip_prefix('?').unwrap_or(r).to_string()
}

/// A value as JSON: a number when it reads as one, else the text.
pub fn scalar(text: &str) -> Value {
    if let Ok(i) = text.parse::<i64>() {
        return Value::from(i);
    }
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && text.chars().all(|c| c.is_ascii_digit() || "+-.eE".contains(c)) => Value::from(x),
        _ => Value::String(text.to_string()),
    }
}

/// A list of (role, value) pairs as the one bindings shape.
pub fn bindings<'a>(pairs: impl IntoIterator<Item = (&'a String, &'a String)>) -> Value {
    Value::Object(pairs.into_iter().map(|(k, v)| (role(k), scalar(v))).collect())
}

/// Every `bindings` in `v`, wherever it is, as a map from role (without `?`) to value.
fn normalize(v: Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.into_iter()
                .map(|(k, v)| {
                    let v = match k.as_str() {
                        "bindings" => as_bindings(v),
                        "source" => as_source(v),
                        _ => normalize(v),
                    };
                    (k, v)
                })
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(normalize).collect()),
        other => other,
    }
}

/// A Rust enum as serde writes it (`"Internal"`, `{"By": 3}`) as `{"kind": "by", "id": 3}`
/// (`id` null for a unit variant).
fn as_source(v: Value) -> Value {
    let snake = |s: &str| s.chars().enumerate().fold(String::new(), |mut o, (i, c)| {
        if c.is_ascii_uppercase() && i > 0 {
            o.push('_');
        }
        o.push(c.to_ascii_lowercase());
        o
    });
    match v {
        Value::String(s) => serde_json::json!({ "kind": snake(&s), "id": null }),
        Value::Object(m) if m.len() == 1 => {
            let (k, id) = m.into_iter().next().unwrap_or_default();
            serde_json::json!({ "kind": snake(&k), "id": id })
        }
        other => normalize(other),
    }
}

fn as_bindings(v: Value) -> Value {
    let text = |v: &Value| match v {
        Value::String(s) => scalar(s),
        other => other.clone(),
    };
    match v {
        Value::Object(m) => Value::Object(m.iter().map(|(k, v)| (role(k), text(v))).collect::<Map<_, _>>()),
        Value::Array(a) if a.iter().all(|p| p.as_array().is_some_and(|p| p.len() == 2 && p[0].is_string())) => Value::Object(
            a.iter()
                .filter_map(|p| p.as_array())
                .map(|p| (role(p[0].as_str().unwrap_or_default()), text(&p[1])))
                .collect(),
        ),
        other => normalize(other),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn bindings_of_every_shape_become_one_map() {
        let v = finish(json!({"a": {"bindings": [["?p", "A"], ["n", "19"]]}, "b": [{"bindings": {"?q": "2.5"}}]}));
        assert_eq!(v, json!({"format": 1, "a": {"bindings": {"p": "A", "n": 19}}, "b": [{"bindings": {"q": 2.5}}]}));
    }

    #[test]
    fn a_source_is_a_kind_and_an_id_whatever_the_variant() {
        let v = finish(json!({"uses": [{"source": "Internal"}, {"source": {"By": 3}}, {"source": {"Unexplained": 7}}]}));
        assert_eq!(
            v["uses"],
            json!([{"source": {"kind": "internal", "id": null}}, {"source": {"kind": "by", "id": 3}}, {"source": {"kind": "unexplained", "id": 7}}])
        );
    }

    #[test]
    fn only_numbers_become_numbers() {
        assert_eq!(scalar("inf"), json!("inf"));
        assert_eq!(scalar("NaN"), json!("NaN"));
        assert_eq!(scalar("-3"), json!(-3));
        assert_eq!(scalar("Base"), json!("Base"));
    }
}
