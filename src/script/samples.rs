//! Per-frame `samples` read compactly. A recording of a long session holds millions of
//! `[x, y]` pairs; the TOML crate would build a tree of every value first (about 600 bytes a
//! sample), so before the file goes to it, the `samples` arrays of `[path]` tables are found
//! with the TOML crate's own streaming lexer (`toml_parser`), read straight into 16 bytes a
//! sample, and blanked in the text handed on (same length, newlines kept, so every span and
//! line number stays right).
//!
//! Anything this reader does not expect (a string, a nested table, an inline `path = {...}`)
//! leaves the array alone, and the TOML crate reads it and reports what is wrong.

use std::borrow::Cow;
use std::ops::Range;

use glam::DVec2;
use toml_parser::Source as TomlSource;
use toml_parser::Span;
use toml_parser::decoder::{IntegerRadix, ScalarKind};
use toml_parser::lexer::{Token, TokenKind};

/// One `samples` array read ahead of the TOML crate.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Found {
    /// Which `[path]` table it belongs to (0 for the first; `[[path]]` tables count up).
    pub table: usize,
    /// Byte range of the array in the file.
    pub span: Range<usize>,
    /// The pairs, in order.
    pub samples: Vec<DVec2>,
    /// Their angle goals, degrees ([`NO_ANGLE`] for a sample without one); empty when no
    /// sample has one.
    pub angles: Vec<f64>,
}

/// A malformed entry, found while reading ahead: byte offset and message.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Malformed {
    /// Byte offset of the entry.
    pub at: usize,
    /// What is wrong, in words (`sample 3: ...`).
    pub message: String,
}

/// The coordinates a sample `[]` (no target in that frame) is read as: a NaN with its own
/// payload, which no number written in the file (`nan` included) can produce.
pub(crate) const FREE: f64 = f64::from_bits(0x7ff8_0000_0000_f4ee);

/// Whether a sample is `[]`.
pub(crate) fn is_free(p: DVec2) -> bool {
    p.x.to_bits() == FREE.to_bits()
}

/// The angle of a sample written without one (`[x, y]` among `[x, y, a]`): a NaN with its own
/// payload, as [`FREE`].
pub(crate) const NO_ANGLE: f64 = f64::from_bits(0x7ff8_0000_0000_a9e1);

/// Whether an angle read is a NaN written in the file (not [`NO_ANGLE`]).
pub(crate) fn given_nan(a: f64) -> bool {
    a.is_nan() && a.to_bits() != NO_ANGLE.to_bits()
}

/// The text with every `samples` array of a `[path]` table blanked, and those arrays read.
pub(crate) fn extract(text: &str) -> Result<(Cow<'_, str>, Vec<Found>), Malformed> {
    let source = TomlSource::new(text);
    let mut lexer = source.lex().peekable();
    let mut found = Vec::new();
    // Where we are: the current table header, the key being read, bracket depth in a value.
    let mut table: Vec<String> = Vec::new();
    let mut path_tables = 0usize;
    let mut in_path = false;
    let mut at_line_start = true;
    let mut key: Vec<String> = Vec::new();
    let mut in_value = false;
    let mut depth = 0i32;
    while let Some(tok) = lexer.next() {
        let kind = tok.kind();
        if kind == TokenKind::Eof {
            break;
        }
        if matches!(kind, TokenKind::Whitespace | TokenKind::Comment) {
            continue;
        }
        if in_value {
            match kind {
                TokenKind::LeftSquareBracket | TokenKind::LeftCurlyBracket => depth += 1,
                TokenKind::RightSquareBracket | TokenKind::RightCurlyBracket => depth -= 1,
                TokenKind::Newline if depth <= 0 => {
                    in_value = false;
                    at_line_start = true;
                }
                _ => {}
            }
            continue;
        }
        match kind {
            TokenKind::Newline => {
                at_line_start = true;
                key.clear();
            }
            TokenKind::LeftSquareBracket if at_line_start && key.is_empty() => {
                // A table header: `[name]` or `[[name]]`.
                let array = lexer
                    .peek()
                    .is_some_and(|t| t.kind() == TokenKind::LeftSquareBracket);
                if array {
                    lexer.next();
                }
                table.clear();
                for t in lexer.by_ref() {
                    match t.kind() {
                        TokenKind::RightSquareBracket | TokenKind::Newline | TokenKind::Eof => {
                            break;
                        }
                        TokenKind::Atom | TokenKind::BasicString | TokenKind::LiteralString => {
                            table.push(key_text(text, t))
                        }
                        _ => {}
                    }
                }
                in_path = table.len() == 1 && table[0] == "path";
                if in_path {
                    path_tables += 1;
                }
                at_line_start = false;
            }
            TokenKind::Atom | TokenKind::BasicString | TokenKind::LiteralString => {
                at_line_start = false;
                key.push(key_text(text, tok));
            }
            TokenKind::Dot => {}
            TokenKind::Equals => {
                let is_samples = in_path && key.len() == 1 && key[0] == "samples";
                key.clear();
                while lexer
                    .peek()
                    .is_some_and(|t| t.kind() == TokenKind::Whitespace)
                {
                    lexer.next();
                }
                let opens = lexer
                    .peek()
                    .is_some_and(|t| t.kind() == TokenKind::LeftSquareBracket);
                if is_samples && opens {
                    let open = lexer.next().expect("peeked");
                    match read_pairs(&source, &mut lexer)? {
                        Ok((samples, angles, end)) => found.push(Found {
                            table: path_tables - 1,
                            span: open.span().start()..end,
                            samples,
                            angles,
                        }),
                        Err(open_brackets) => {
                            // Not plain pairs: the TOML crate reads it. Skip to its end.
                            depth = open_brackets;
                            in_value = true;
                            continue;
                        }
                    }
                }
                in_value = true;
                depth = 0;
            }
            _ => {
                at_line_start = false;
            }
        }
    }
    if found.is_empty() {
        return Ok((Cow::Borrowed(text), found));
    }
    let mut bytes = text.as_bytes().to_vec();
    for f in &found {
        let s = &mut bytes[f.span.clone()];
        let last = s.len() - 1;
        for (i, b) in s.iter_mut().enumerate() {
            *b = match (i, *b) {
                (0, _) => b'[',
                (1, _) => b']',
                (_, b'\n') => b'\n',
                (_, b'\r') => b'\r',
                _ => b' ',
            };
        }
        debug_assert!(last >= 1);
    }
    // Only ASCII was written over whole multi-byte characters or ASCII, so it stays UTF-8.
    let blanked = String::from_utf8(bytes).map_err(|_| Malformed {
        at: 0,
        message: "not UTF-8".into(),
    })?;
    Ok((Cow::Owned(blanked), found))
}

/// A key or table-name part as written (quotes removed; escapes are not expected in names
/// that matter here, and such a name simply does not match).
fn key_text(text: &str, t: Token) -> String {
    let raw = &text[t.span().start()..t.span().end()];
    match t.kind() {
        TokenKind::BasicString | TokenKind::LiteralString => {
            raw.trim_matches(|c| c == '"' || c == '\'').to_string()
        }
        _ => raw.to_string(),
    }
}

/// The pairs of a `samples` array, their angles, and the byte offset just past it.
type Pairs = (Vec<DVec2>, Vec<f64>, usize);

/// Reads `[x, y], [x, y, a], ...]` after the opening bracket. `Ok(Ok(..))`: the pairs, their
/// angles (see [`Found::angles`]) and the byte offset just past the closing bracket;
/// `Ok(Err(depth))`: something other than number pairs, left to the TOML crate (`depth`
/// brackets are open where reading stopped); `Err`: a pair of the wrong size.
fn read_pairs<'i, I>(
    source: &TomlSource<'i>,
    lexer: &mut std::iter::Peekable<I>,
) -> Result<Result<Pairs, i32>, Malformed>
where
    I: Iterator<Item = Token>,
{
    let mut out = Vec::new();
    let mut angles: Vec<f64> = Vec::new();
    let mut pair: Vec<f64> = Vec::with_capacity(3);
    let mut pair_start = 0usize;
    let mut inside = false;
    let mut scratch = String::new();
    while let Some(tok) = lexer.next() {
        match tok.kind() {
            TokenKind::Whitespace | TokenKind::Newline | TokenKind::Comment | TokenKind::Comma => {}
            TokenKind::LeftSquareBracket if !inside => {
                inside = true;
                pair.clear();
                pair_start = tok.span().start();
            }
            TokenKind::RightSquareBracket if inside => {
                inside = false;
                if pair.is_empty() {
                    // `[]`: no target in this frame (a skeleton's free effector).
                    out.push(DVec2::splat(FREE));
                    if !angles.is_empty() {
                        angles.push(NO_ANGLE);
                    }
                    continue;
                }
                if pair.len() != 2 && pair.len() != 3 {
                    return Err(Malformed {
                        at: pair_start,
                        message: format!(
                            "sample {}: expected [x, y] or [x, y, angle] (two or three numbers), got {} number{}",
                            out.len(),
                            pair.len(),
                            if pair.len() == 1 { "" } else { "s" }
                        ),
                    });
                }
                if let Some(&a) = pair.get(2) {
                    if angles.is_empty() {
                        angles.resize(out.len(), NO_ANGLE);
                    }
                    angles.push(a);
                } else if !angles.is_empty() {
                    angles.push(NO_ANGLE);
                }
                out.push(DVec2::new(pair[0], pair[1]));
            }
            TokenKind::RightSquareBracket => {
                return Ok(Ok((out, angles, tok.span().end())));
            }
            TokenKind::Atom if inside => {
                // A float is lexed as atoms and dots (`1`, `.`, `5e3`): join what touches.
                let start = tok.span().start();
                let mut end = tok.span().end();
                while let Some(next) = lexer.peek() {
                    if matches!(next.kind(), TokenKind::Atom | TokenKind::Dot)
                        && next.span().start() == end
                    {
                        end = next.span().end();
                        lexer.next();
                    } else {
                        break;
                    }
                }
                let Some(raw) = source.get(Span::new_unchecked(start, end)) else {
                    return Ok(Err(2));
                };
                scratch.clear();
                let mut bad = false;
                let kind = raw.decode_scalar(&mut scratch, &mut |_| bad = true);
                let ok_kind = matches!(
                    kind,
                    ScalarKind::Float | ScalarKind::Integer(IntegerRadix::Dec)
                );
                if bad || !ok_kind {
                    return Ok(Err(2));
                }
                let Ok(v) = scratch.parse::<f64>() else {
                    return Ok(Err(2));
                };
                pair.push(v);
                if pair.len() > 3 {
                    return Err(Malformed {
                        at: pair_start,
                        message: format!(
                            "sample {}: expected [x, y] or [x, y, angle] (two or three numbers), got more",
                            out.len()
                        ),
                    });
                }
            }
            _ => return Ok(Err(1 + i32::from(inside))),
        }
    }
    Ok(Err(1 + i32::from(inside)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_and_blanks_samples_of_path_only() {
        let text =
            "[chain]\nsamples = 3\n[path]\n# c\nsamples = [[1, 2.5],\n  [-3e1, 4_0]] # end\n";
        let (blanked, found) = extract(text).unwrap();
        assert_eq!(found.len(), 1);
        assert_eq!(
            found[0].samples,
            vec![DVec2::new(1.0, 2.5), DVec2::new(-30.0, 40.0)]
        );
        assert_eq!(blanked.len(), text.len());
        assert_eq!(blanked.lines().count(), text.lines().count());
        assert!(blanked.contains("samples = []"), "{blanked}");
        assert!(blanked.contains("samples = 3"), "{blanked}");
    }

    #[test]
    fn wrong_pair_size_is_reported_at_the_pair() {
        let text = "[path]\nsamples = [[1, 2], [3, 4, 5, 6]]\n";
        let e = extract(text).unwrap_err();
        assert_eq!(&text[e.at..e.at + 1], "[");
        assert!(e.message.contains("sample 1"), "{}", e.message);
        let e = extract("[path]\nsamples = [[1]]\n").unwrap_err();
        assert!(e.message.contains("got 1 number"), "{}", e.message);
    }

    #[test]
    fn anything_else_is_left_to_toml() {
        for text in [
            "[path]\nsamples = [[\"a\", 2]]\n",
            "[path]\nsamples = [[0x10, 2]]\n",
            "[path]\nsamples = [[1, 2], {x = 1}]\n",
            "path = { samples = [[1, 2]] }\n",
            "[path]\nsamples = [[.5, 2]]\n",
        ] {
            let (blanked, found) = extract(text).unwrap();
            assert!(found.is_empty(), "{text}");
            assert_eq!(blanked, text);
        }
    }
}
