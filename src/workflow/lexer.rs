//! Tokens of the workflow language, produced with nom. Comments run from `#`
//! to the end of the line (`\n`, `\r\n` or a lone `\r`); whitespace and
//! newlines only separate tokens.

use super::diagnostics::{Diagnostic, Diagnostics};
use super::source::{SourceId, Span};
use nom::branch::alt;
use nom::bytes::complete::{tag, take_while, take_while1};
use nom::character::complete::{anychar, char, digit1, none_of, one_of};
use nom::combinator::{opt, recognize};
use nom::multi::many0;
use nom::sequence::pair;
use nom::{IResult, Parser};

#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    Ident(String),
    Number(f64),
    Str(String),
    LBrace,
    RBrace,
    LParen,
    RParen,
    LBracket,
    RBracket,
    Comma,
    Slash,
    Star,
    Caret,
}

impl Tok {
    /// How the token is named in "expected ..., found ..." messages.
    pub fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Number(_) => "a number".into(),
            Tok::Str(_) => "a string".into(),
            Tok::LBrace => "`{`".into(),
            Tok::RBrace => "`}`".into(),
            Tok::LParen => "`(`".into(),
            Tok::RParen => "`)`".into(),
            Tok::LBracket => "`[`".into(),
            Tok::RBracket => "`]`".into(),
            Tok::Comma => "`,`".into(),
            Tok::Slash => "`/`".into(),
            Tok::Star => "`*`".into(),
            Tok::Caret => "`^`".into(),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Token {
    pub tok: Tok,
    pub span: Span,
}

fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_'
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// A character that starts no token, comment or whitespace.
fn is_stray(c: char) -> bool {
    !(c.is_whitespace()
        || is_ident_start(c)
        || c.is_ascii_digit()
        || matches!(c, '.' | '-' | '"' | '#')
        || punct(c).is_some())
}

fn ident(i: &str) -> IResult<&str, &str> {
    recognize(pair(take_while1(is_ident_start), take_while(is_ident_char))).parse(i)
}

/// `-1.5e-3`, `42`, `.5`: an optional minus, digits with an optional
/// fraction, an optional exponent.
fn number(i: &str) -> IResult<&str, &str> {
    let mantissa = alt((
        recognize((digit1, opt(pair(char('.'), opt(digit1))))),
        recognize((char('.'), digit1)),
    ));
    let exponent = recognize((one_of("eE"), opt(one_of("+-")), digit1));
    recognize((opt(char('-')), mantissa, opt(exponent))).parse(i)
}

fn whitespace_and_comments(i: &str) -> IResult<&str, ()> {
    let ws = take_while1(|c: char| c.is_whitespace());
    let comment = recognize(pair(char('#'), take_while(|c| c != '\n' && c != '\r')));
    many0(alt((ws, comment))).map(|_| ()).parse(i)
}

enum StrErr {
    Unterminated,
    BadEscape(char),
}

/// A double-quoted string on one line, with `\"`, `\\` and `\n` escapes.
fn string(i: &str) -> IResult<&str, Result<String, StrErr>> {
    let (mut rest, _) = tag("\"").parse(i)?;
    let mut out = String::new();
    loop {
        let step: IResult<&str, char> = alt((none_of("\"\\\n\r"), char('\\'))).parse(rest);
        match step {
            Ok((r, '\\')) => match anychar::<_, nom::error::Error<&str>>(r) {
                Ok((r2, c @ ('"' | '\\'))) => {
                    out.push(c);
                    rest = r2;
                }
                Ok((r2, 'n')) => {
                    out.push('\n');
                    rest = r2;
                }
                Ok((r2, c)) => return Ok((r2, Err(StrErr::BadEscape(c)))),
                Err(_) => return Ok((r, Err(StrErr::Unterminated))),
            },
            Ok((r, c)) => {
                out.push(c);
                rest = r;
            }
            Err(_) => {
                return match char::<_, nom::error::Error<&str>>('"').parse(rest) {
                    Ok((r, _)) => Ok((r, Ok(out))),
                    Err(_) => Ok((rest, Err(StrErr::Unterminated))),
                };
            }
        }
    }
}

fn punct(c: char) -> Option<Tok> {
    Some(match c {
        '{' => Tok::LBrace,
        '}' => Tok::RBrace,
        '(' => Tok::LParen,
        ')' => Tok::RParen,
        '[' => Tok::LBracket,
        ']' => Tok::RBracket,
        ',' => Tok::Comma,
        '/' => Tok::Slash,
        '*' => Tok::Star,
        '^' => Tok::Caret,
        _ => return None,
    })
}

/// Splits `text` into tokens. Lexical errors are reported and skipped so
/// that one pass finds as many independent errors as possible.
pub fn lex(text: &str, source: SourceId, diags: &mut Diagnostics) -> Vec<Token> {
    let mut tokens = Vec::new();
    let mut rest = text;
    let offset = |r: &str| text.len() - r.len();
    loop {
        if let Ok((r, ())) = whitespace_and_comments(rest) {
            rest = r;
        }
        let Some(c) = rest.chars().next() else { break };
        let start = offset(rest);
        let span_to = |r: &str| Span::new(source, start, text.len() - r.len());
        if is_ident_start(c) {
            let (r, word) = ident(rest).expect("identifier start was checked");
            tokens.push(Token {
                tok: Tok::Ident(word.to_string()),
                span: span_to(r),
            });
            rest = r;
        } else if c.is_ascii_digit() || c == '.' || c == '-' {
            match number(rest) {
                Ok((r, lit)) => {
                    let span = span_to(r);
                    match lit.parse::<f64>() {
                        Ok(v) if v.is_finite() => tokens.push(Token {
                            tok: Tok::Number(v),
                            span,
                        }),
                        _ => diags.push(
                            Diagnostic::error(span, format!("number `{lit}` is out of range"))
                                .with_hint("numbers must be finite double-precision values"),
                        ),
                    }
                    // `1.5.2` or `3x`: a number glued to more characters.
                    if r.starts_with(|c: char| is_ident_char(c) || c == '.') {
                        let glued = r.find(|c: char| !(is_ident_char(c) || c == '.')).unwrap_or(r.len());
                        let bad = Span::new(source, start, offset(r) + glued);
                        diags.push(
                            Diagnostic::error(
                                bad,
                                format!("malformed number `{}`", &rest[..offset(r) + glued - start]),
                            )
                            .with_hint("separate a unit from its number with a space, e.g. `5 km/s`"),
                        );
                        rest = &r[glued..];
                    } else {
                        rest = r;
                    }
                }
                Err(_) => {
                    let span = Span::new(source, start, start + 1);
                    diags.push(
                        Diagnostic::error(span, format!("unexpected `{c}`"))
                            .with_hint("a minus sign must be followed by digits, e.g. `-9.81`"),
                    );
                    rest = &rest[c.len_utf8()..];
                }
            }
        } else if c == '"' {
            let (r, s) = string(rest).expect("quote was checked");
            match s {
                Ok(s) => tokens.push(Token {
                    tok: Tok::Str(s),
                    span: span_to(r),
                }),
                Err(StrErr::Unterminated) => diags.push(
                    Diagnostic::error(span_to(r), "unterminated string")
                        .with_hint("close the string with `\"` on the same line"),
                ),
                Err(StrErr::BadEscape(e)) => diags.push(
                    Diagnostic::error(span_to(r), format!("unknown escape `\\{e}` in string"))
                        .with_hint("strings accept the escapes \\\" \\\\ and \\n"),
                ),
            }
            rest = r;
        } else if let Some(tok) = punct(c) {
            tokens.push(Token {
                tok,
                span: Span::new(source, start, start + 1),
            });
            rest = &rest[1..];
        } else {
            // A run of stray characters is one error, not one per character.
            let len = rest.find(|c: char| !is_stray(c)).unwrap_or(rest.len());
            let span = Span::new(source, start, start + len);
            let count = rest[..len].chars().count();
            let shown = if c.is_control() {
                format!("character U+{:04X}", c as u32)
            } else {
                format!("character `{c}`")
            };
            let msg = if count == 1 {
                format!("unexpected {shown}")
            } else {
                format!("unexpected {shown} and {} more stray characters", count - 1)
            };
            diags.push(Diagnostic::error(span, msg));
            rest = &rest[len..];
        }
    }
    tokens
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toks(text: &str) -> (Vec<Tok>, usize) {
        let mut d = Diagnostics::default();
        let t = lex(text, SourceId(0), &mut d);
        (t.into_iter().map(|t| t.tok).collect(), d.len())
    }

    #[test]
    fn lexes_every_token_kind() {
        let (t, errs) = toks("body x { v (0, -9.81) m/s^2 # c\n s \"a\\\"b\" [1e3, .5] * }");
        assert_eq!(errs, 0);
        use Tok::*;
        assert_eq!(
            t,
            vec![
                Ident("body".into()),
                Ident("x".into()),
                LBrace,
                Ident("v".into()),
                LParen,
                Number(0.0),
                Comma,
                Number(-9.81),
                RParen,
                Ident("m".into()),
                Slash,
                Ident("s".into()),
                Caret,
                Number(2.0),
                Ident("s".into()),
                Str("a\"b".into()),
                LBracket,
                Number(1000.0),
                Comma,
                Number(0.5),
                RBracket,
                Star,
                RBrace
            ]
        );
    }

    #[test]
    fn lexical_errors_are_reported_and_skipped() {
        let (t, errs) = toks("a \"open\nb 1e999 c @ 3km -x");
        assert_eq!(errs, 5, "{t:?}");
        assert!(t.contains(&Tok::Ident("c".into())));
    }
}
