//! A clearer parse error for a number with a decimal point or an exponent where the scene
//! format takes an integer (`nodes_per_diameter: 96.0`, `max_steps: 2e5`). RON reads the integer
//! part and then stops at the `.` ("Expected comma") or at the `e` ("Invalid digit"), which
//! points at the right place but says nothing about integers; every integer field of every
//! struct gets the better message here, without a list of fields to keep in step with the types.

use ron::error::{Error, Position, SpannedError};

/// `error`, reworded when it is RON stopping inside a float literal given for an integer.
pub(super) fn explain(text: &str, error: SpannedError) -> SpannedError {
    let integer_stop = matches!(
        error.code,
        Error::ExpectedComma
            | Error::ExpectedStructLikeEnd
            | Error::ExpectedOptionEnd
            | Error::ExpectedArrayEnd
            | Error::ExpectedMapEnd
            | Error::InvalidIntegerDigit { .. }
            | Error::ExpectedInteger
    );
    if !integer_stop {
        return error;
    }
    let Some(at) = byte_offset(text, error.span.start) else {
        return error;
    };
    let Some((start, token)) = float_token(text, at) else {
        return error;
    };
    // RON stops after the integer part ("Expected comma" at the `.`) or reports a bad digit at the
    // token's start; a float where a float is welcome never errs inside the token.
    if at == start && !matches!(error.code, Error::InvalidIntegerDigit { .. }) {
        return error;
    }
    let what = match field_before(&text[..start]) {
        Some(field) => format!("`{field}` takes an integer"),
        None => "expected an integer".to_string(),
    };
    let whole = token
        .split(['.', 'e', 'E'])
        .next()
        .filter(|s| !s.is_empty())
        .unwrap_or("0");
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let col = text[line_start..start].chars().count() + 1;
    SpannedError {
        code: Error::Message(format!(
            "{what} (a whole number without a decimal point or exponent, e.g. `{whole}`), got `{token}`"
        )),
        span: ron::error::Span {
            start: Position {
                line: error.span.start.line,
                col,
            },
            end: error.span.end,
        },
    }
}

/// The byte offset of a RON position (1-based line and character column).
fn byte_offset(text: &str, p: Position) -> Option<usize> {
    let line_start = if p.line <= 1 {
        0
    } else {
        text.match_indices('\n').nth(p.line - 2)?.0 + 1
    };
    let line = &text[line_start..];
    let within = line
        .char_indices()
        .nth(p.col.saturating_sub(1))
        .map_or(line.len(), |(i, _)| i);
    Some(line_start + within)
}

/// The number literal around byte `at` (start and text) if it is a float (has a `.` or an
/// exponent and parses as one).
fn float_token(text: &str, at: usize) -> Option<(usize, &str)> {
    let bytes = text.as_bytes();
    let part = |i: usize| {
        let c = bytes[i];
        c.is_ascii_digit()
            || matches!(c, b'.' | b'_' | b'e' | b'E')
            || (matches!(c, b'+' | b'-') && i > 0 && matches!(bytes[i - 1], b'e' | b'E'))
    };
    let mut start = at.min(bytes.len());
    while start > 0 && part(start - 1) {
        start -= 1;
    }
    let mut end = start;
    while end < bytes.len() && part(end) {
        end += 1;
    }
    let token = &text[start..end];
    let first_digit = token.bytes().next().is_some_and(|c| c.is_ascii_digit());
    let float_like = token.contains(['.', 'e', 'E']);
    let parses = token.replace('_', "").parse::<f64>().is_ok();
    (end > at && first_digit && float_like && parses).then_some((start, token))
}

/// The field a value starting at the end of `before` belongs to: `name: 96.0` or
/// `name: Some(96.0)`.
fn field_before(before: &str) -> Option<&str> {
    let mut s = before.trim_end();
    if let Some(rest) = s.strip_suffix('(') {
        s = rest.trim_end().strip_suffix("Some")?.trim_end();
    }
    let s = s.strip_suffix(':')?.trim_end();
    let name_start = s
        .rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .map_or(0, |i| i + 1);
    let name = &s[name_start..];
    (!name.is_empty() && !name.starts_with(|c: char| c.is_ascii_digit())).then_some(name)
}

#[cfg(test)]
mod tests {
    fn message(text: &str) -> String {
        match crate::scene::from_str(text) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("accepted"),
        }
    }

    const BASE: &str = include_str!("../../tests/scenes/ok/small_intact.ron");

    #[test]
    fn floats_for_integer_fields_say_an_integer_is_expected() {
        for (from, to, field, token) in [
            (
                "nodes_per_diameter: 32",
                "nodes_per_diameter: 32.0",
                "nodes_per_diameter",
                "32.0",
            ),
            ("version: 1", "version: 1.0", "version", "1.0"),
            ("max_steps: 20000", "max_steps: 2e4", "max_steps", "2e4"),
            (
                "max_steps: 20000",
                "max_steps: 20000.5",
                "max_steps",
                "20000.5",
            ),
            (
                "max_steps: 20000)",
                "max_steps: 20000.0)",
                "max_steps",
                "20000.0",
            ),
            (
                "stop: (",
                "output: (snapshot_every: Some(500.0)), stop: (",
                "snapshot_every",
                "500.0",
            ),
        ] {
            let text = BASE.replacen(from, to, 1);
            let m = message(&text);
            assert!(
                m.contains(&format!("`{field}` takes an integer"))
                    && m.contains(&format!("got `{token}`")),
                "{to}: {m}"
            );
        }
    }

    #[test]
    fn other_errors_keep_their_message() {
        // A float where a string is expected, and a real missing comma.
        let m = message(&BASE.replacen("name: \"small_intact\"", "name: 1.5", 1));
        assert!(!m.contains("integer"), "{m}");
        let m = message(&BASE.replacen("version: 1,", "version: 1 seed: 2,", 1));
        assert!(m.contains("Expected comma"), "{m}");
    }
}
