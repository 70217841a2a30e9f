//! Pretty JSON text with its large arrays written straight into it: the same bytes as
//! `serde_json::to_string_pretty` of the whole value (every line after the first indented by
//! `pad` more spaces, as `jamcheck simulate --json` nests its objects), without building,
//! printing and dropping a JSON value per entry. A run of 10⁶ agents prints arrays of 10⁶
//! entries per agent and per edge (the scenario's lists, the attempt and success counts).
//!
//! ```text
//! small value: { …, "key": "\u0001key", … }      (each array replaced by its placeholder)
//! pretty text: …\n    "key": "\u0001key",\n …   (serde_json, the placeholder on its own line)
//! output:      …\n    "key": [\n      e₁,\n      e₂\n    ],\n …   (the array at that line's depth)
//! ```
//! A placeholder's line is found by its key and value at the start of a line: a JSON string
//! holds no unescaped quote and no line feed, so no string of the value can hold that text.
use serde_json::Value;

/// The string that stands for array `key` in the small value of [`pretty_with_arrays`] (a
/// control character, printed escaped, then the key).
pub fn placeholder(key: &str) -> String {
    format!("\u{1}{key}")
}

/// One large array of a value: its key, and what appends its pretty JSON when the key is at
/// `depth` spaces (e.g. [`push_list`]).
pub struct Array<'a> {
    /// The key (unique in its object).
    pub key: &'a str,
    /// Appends the array, given the depth of its key.
    pub write: &'a dyn Fn(&mut String, usize),
}

/// `serde_json::to_string_pretty` of a value with every line after the first indented by `pad`
/// spaces, from `small` (the value with each of `arrays` replaced by its [`placeholder`]) and
/// the arrays' writers; `full()` (the whole value) is printed instead if a placeholder is not
/// found on a line of its own (not reached: serde_json prints every object entry on its own
/// line). `capacity` is a guess of the output's length.
///
/// # Errors
/// serde_json's, if it cannot print the value.
pub fn pretty_with_arrays(
    small: &Value,
    arrays: &[Array<'_>],
    pad: usize,
    capacity: usize,
    full: &dyn Fn() -> Value,
) -> Result<String, serde_json::Error> {
    let text = serde_json::to_string_pretty(small)?;
    let indent = " ".repeat(pad);
    // Placeholders in the order they appear (at most one each: a key is unique in its
    // object), with their line's indentation.
    // (position, length of `"key": `, length of the line's text, column, array)
    let mut at: Vec<(usize, usize, usize, usize, &Array<'_>)> = arrays
        .iter()
        .filter_map(|array| {
            let (p, key_len, len, column) = placeholder_line(&text, array.key)?;
            Some((p, key_len, len, column, array))
        })
        .collect();
    if at.len() != arrays.len() {
        let mut out = String::new();
        push_nested(&mut out, &serde_json::to_string_pretty(&full())?, &indent);
        return Ok(out);
    }
    at.sort_unstable_by_key(|e| e.0);
    let mut out = String::with_capacity(text.len() + capacity);
    let mut from = 0;
    for (p, key_len, len, column, array) in at {
        push_nested(&mut out, &text[from..p + key_len], &indent);
        (array.write)(&mut out, pad + column);
        from = p + len;
    }
    push_nested(&mut out, &text[from..], &indent);
    Ok(out)
}

/// Where the placeholder of array `key` is in the pretty `text`: (its position, the length of
/// `"key": `, the length of the line's text, its column), at the first occurrence that starts
/// its line after the indentation.
fn placeholder_line(text: &str, key: &str) -> Option<(usize, usize, usize, usize)> {
    let key_text = format!("{}: ", Value::String(key.to_string()));
    let line = format!("{key_text}{}", Value::String(placeholder(key)));
    text.match_indices(&line).find_map(|(p, _)| {
        let line_start = text[..p].rfind('\n').map_or(0, |k| k + 1);
        let column = p - line_start;
        text[line_start..p].bytes().all(|b| b == b' ').then_some((
            p,
            key_text.len(),
            line.len(),
            column,
        ))
    })
}

/// Append `items` as serde_json's pretty array whose key is at `depth` spaces: each item on a
/// line of its own at `depth + 2` spaces (`write` is given that indentation), `[]` if none.
pub fn push_list<'a, T: 'a>(
    out: &mut String,
    depth: usize,
    items: impl IntoIterator<Item = &'a T>,
    write: impl Fn(&mut String, &T, &str),
) {
    // (a flush that keeps everything cannot fail)
    let _ = list_into(out, depth, items, write, &mut |_| Ok(()));
}

/// [`push_list`], handing `out` to `flush` after each item (which may drain it).
fn list_into<'a, T: 'a>(
    out: &mut String,
    depth: usize,
    items: impl IntoIterator<Item = &'a T>,
    mut write: impl FnMut(&mut String, &T, &str),
    flush: &mut dyn FnMut(&mut String) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let mut items = items.into_iter().peekable();
    if items.peek().is_none() {
        out.push_str("[]");
        return Ok(());
    }
    let item = " ".repeat(depth + 2);
    out.push('[');
    for (k, v) in items.enumerate() {
        if k > 0 {
            out.push(',');
        }
        out.push('\n');
        out.push_str(&item);
        write(out, v, &item);
        flush(out)?;
    }
    out.push('\n');
    out.push_str(&item[2..]);
    out.push(']');
    Ok(())
}

/// `serde_json::to_string_pretty` of a value with one long array of objects, written to `w`
/// as it goes: `small` is the value with the array at `key` replaced by its [`placeholder`],
/// and `item(x)` the JSON of one of `items`. Only one item's value and text are held at a time
/// (a `check` of 10⁵ agents has 2·10⁶ rows: their values would take ≈ 20 GB). `full()` (the
/// whole value) is printed instead if the placeholder is not found on a line of its own.
///
/// # Errors
/// The writer's, or serde_json's (as an I/O error) if it cannot print a value.
pub fn write_pretty_with_list<T>(
    w: &mut dyn std::io::Write,
    small: &Value,
    key: &str,
    items: &[T],
    item: impl Fn(&T) -> Value,
    full: &dyn Fn() -> Value,
) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(small)?;
    let Some((p, key_len, len, column)) = placeholder_line(&text, key) else {
        return w.write_all(serde_json::to_string_pretty(&full())?.as_bytes());
    };
    w.write_all(&text.as_bytes()[..p + key_len])?;
    let mut out = String::new();
    // (an item that cannot be printed stops the list at the next flush)
    let error = std::cell::Cell::new(None);
    let write = |out: &mut String, x: &T, indent: &str| match serde_json::to_string_pretty(&item(x))
    {
        Ok(t) => push_nested(out, &t, indent),
        Err(e) => error.set(Some(e)),
    };
    list_into(&mut out, column, items, write, &mut |out| {
        if let Some(e) = error.take() {
            return Err(e.into());
        }
        if out.len() >= 1 << 16 {
            w.write_all(out.as_bytes())?;
            out.clear();
        }
        Ok(())
    })?;
    w.write_all(out.as_bytes())?;
    w.write_all(&text.as_bytes()[p + len..])
}

/// Append `text` with `indent` after every line feed (as `jamcheck simulate` nests a pretty
/// JSON text: serde_json's pretty text has no carriage return, its strings escape them).
pub fn push_nested(out: &mut String, text: &str, indent: &str) {
    let mut lines = text.split('\n');
    if let Some(first) = lines.next() {
        out.push_str(first);
    }
    for line in lines {
        out.push('\n');
        out.push_str(indent);
        out.push_str(line);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// The reference: the whole value pretty printed, every line after the first indented.
    fn reference(v: &Value, pad: usize) -> String {
        serde_json::to_string_pretty(v)
            .unwrap()
            .replace('\n', &format!("\n{}", " ".repeat(pad)))
    }

    /// Arrays at the top, nested in objects, empty, of numbers and of strings, next to keys
    /// and strings that hold the placeholders' own text: the bytes of the whole value.
    #[test]
    fn arrays_written_into_the_text_are_the_pretty_printed_value() {
        let nums: Vec<u64> = (0..40).map(|i| i * 7919 % 1000).collect();
        let strs: Vec<String> = (0..5).map(|i| format!("{i}/7")).collect();
        let full = |small: bool| {
            let a = |key: &str, v: Value| {
                if small {
                    Value::String(placeholder(key))
                } else {
                    v
                }
            };
            json!({
                "name": "\"a\": \"\\u0001a\" and \u{1}a",
                "a": a("a", json!(nums)),
                "inner": {"b": a("b", json!(strs)), "z": 1, "deep": {"c": a("c", json!([]))}},
                "\u{1}a": "\u{1}b",
                "tail": [1, 2],
            })
        };
        let write_nums = |out: &mut String, depth: usize| {
            push_list(out, depth, &nums, |out, v, _| out.push_str(&v.to_string()))
        };
        let write_strs = |out: &mut String, depth: usize| {
            push_list(out, depth, &strs, |out, v, _| {
                out.push_str(&Value::String(v.clone()).to_string())
            })
        };
        let write_none =
            |out: &mut String, depth: usize| push_list(out, depth, &[] as &[u64], |_, _, _| ());
        let arrays = [
            Array {
                key: "a",
                write: &write_nums,
            },
            Array {
                key: "b",
                write: &write_strs,
            },
            Array {
                key: "c",
                write: &write_none,
            },
        ];
        for pad in [0, 1, 4] {
            let got = pretty_with_arrays(&full(true), &arrays, pad, 0, &|| full(false)).unwrap();
            assert_eq!(got, reference(&full(false), pad), "pad {pad}");
        }
        // A placeholder that is not printed (no such key): the whole value instead.
        let ghost = [Array {
            key: "ghost",
            write: &write_nums,
        }];
        let got = pretty_with_arrays(&full(false), &ghost, 2, 0, &|| full(false)).unwrap();
        assert_eq!(got, reference(&full(false), 2));
    }

    /// A long array of objects written to a writer as it goes is the pretty printed value:
    /// none, one and 3000 rows (past the 64 KB flush), rows with nested objects, arrays and
    /// strings that hold the placeholder's text, the array first, last and next to a nested
    /// key of the same name; and the whole value when the placeholder is not there.
    #[test]
    fn a_list_written_as_it_goes_is_the_pretty_printed_value() {
        let row = |k: &u64| {
            json!({
                "k": k,
                "name": format!("\"checks\": \"\\u0001checks\" {k}"),
                "inner": {"a": [k, k + 1], "b": null, "c": {}},
                "list": [],
                "x": *k as f64 / 7.0,
            })
        };
        for n in [0u64, 1, 3000] {
            let items: Vec<u64> = (0..n).collect();
            let rows = || Value::Array(items.iter().map(row).collect());
            let shapes = [
                |v: Value| json!({"checks": v, "z": 1}),
                |v: Value| json!({"a": "\u{1}checks", "checks": v}),
                |v: Value| json!({"a": 1, "checks": v, "zz": {"checks": 2}}),
            ];
            for shape in shapes {
                let mut got = Vec::new();
                write_pretty_with_list(
                    &mut got,
                    &shape(Value::String(placeholder("checks"))),
                    "checks",
                    &items,
                    row,
                    &|| shape(rows()),
                )
                .unwrap();
                assert_eq!(
                    String::from_utf8(got).unwrap(),
                    reference(&shape(rows()), 0),
                    "{n} rows"
                );
            }
            // A writer that fails (a full disk, a closed pipe) stops the list with its error.
            struct Full(usize);
            impl std::io::Write for Full {
                fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
                    if self.0 < b.len() {
                        return Err(std::io::ErrorKind::StorageFull.into());
                    }
                    self.0 -= b.len();
                    Ok(b.len())
                }
                fn flush(&mut self) -> std::io::Result<()> {
                    Ok(())
                }
            }
            let small = json!({"checks": placeholder("checks")});
            let full = || json!({"checks": rows()});
            let e = write_pretty_with_list(&mut Full(5000), &small, "checks", &items, row, &full);
            assert_eq!(
                e.map_err(|e| e.kind()).err(),
                (n == 3000).then_some(std::io::ErrorKind::StorageFull)
            );
            // No placeholder: the whole value.
            let mut got = Vec::new();
            let full = json!({"checks": rows()});
            write_pretty_with_list(
                &mut got,
                &json!({"other": 1}),
                "checks",
                &items,
                row,
                &|| full.clone(),
            )
            .unwrap();
            assert_eq!(String::from_utf8(got).unwrap(), reference(&full, 0));
        }
    }
}
