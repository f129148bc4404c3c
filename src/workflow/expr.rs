//! Expressions for spatially varying initial conditions, written as strings
//! in a workflow: `density "1 + 0.5*tanh((y - 0.25)/0.025)"`. Parsed with
//! nom into a small tree and evaluated in SI at each particle position.
//!
//! Grammar: `expr := cmp (('<' | '>' | '<=' | '>=') cmp)?`, `cmp := term
//! (('+' | '-') term)*`, `term := unary (('*' | '/') unary)*`, `unary := '-' unary |
//! power`, `power := atom ('^' unary)?`, `atom := NUMBER | NAME | NAME
//! '(' expr (',' expr)* ')' | '(' expr ')'`. Variables: `x`, `y`, `z`, `r`
//! (distance from the origin), `pi`. Functions: `sin cos tan exp log sqrt
//! abs tanh min max if(c, a, b)` (a comparison is 1 when true, 0 when false).

use nom::branch::alt;
use nom::bytes::complete::{tag, take_while1};
use nom::character::complete::{char, multispace0};
use nom::combinator::{map, opt, recognize};
use nom::sequence::{delimited, pair, preceded};
use nom::{IResult, Parser};
use serde::{Deserialize, Serialize};

/// A parsed expression; serialised as its source text.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Expr {
    text: String,
    #[serde(skip)]
    node: Node,
}

#[derive(Clone, Debug, PartialEq, Default)]
enum Node {
    #[default]
    Zero,
    Num(f64),
    Var(usize),
    Neg(Box<Node>),
    Bin(Op, Box<Node>, Box<Node>),
    /// `a + b - c ...` or `a * b / c ...`: a flat list, so that a long sum
    /// costs no stack depth to evaluate, compare or drop.
    Chain(Box<Node>, Vec<(Op, Node)>),
    Call(Func, Vec<Node>),
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Lt,
    Gt,
    Le,
    Ge,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Func {
    Sin,
    Cos,
    Tan,
    Exp,
    Log,
    Sqrt,
    Abs,
    Tanh,
    Min,
    Max,
    If,
}

const FUNCS: &[(&str, Func, usize)] = &[
    ("sin", Func::Sin, 1),
    ("cos", Func::Cos, 1),
    ("tan", Func::Tan, 1),
    ("exp", Func::Exp, 1),
    ("log", Func::Log, 1),
    ("sqrt", Func::Sqrt, 1),
    ("abs", Func::Abs, 1),
    ("tanh", Func::Tanh, 1),
    ("min", Func::Min, 2),
    ("max", Func::Max, 2),
    ("if", Func::If, 3),
];

/// Variables by index: x, y, z, r.
const VARS: &[&str] = &["x", "y", "z", "r"];

/// Deepest nesting of parentheses, calls, unary minus and powers accepted:
/// far beyond any real profile, and far below what would exhaust the stack.
pub const MAX_DEPTH: usize = 256;

impl Expr {
    /// Parses `text`; the error names what is wrong and where (byte offset).
    pub fn parse(text: &str) -> Result<Expr, (usize, String)> {
        let mut ctx = Ctx {
            len: text.len(),
            depth: 0,
            unknown: None,
        };
        let result = expr(text, &mut ctx);
        if let Some((offset, msg)) = ctx.unknown {
            return Err((offset, msg));
        }
        match result {
            Ok((rest, node)) => {
                let rest_trim = rest.trim_start();
                if rest_trim.is_empty() {
                    Ok(Expr {
                        text: text.to_string(),
                        node,
                    })
                } else {
                    Err((
                        text.len() - rest_trim.len(),
                        format!(
                            "unexpected `{}` in expression",
                            rest_trim.chars().next().expect("non-empty")
                        ),
                    ))
                }
            }
            Err(_) => Err((0, "not a valid expression".to_string())),
        }
    }

    pub fn text(&self) -> &str {
        &self.text
    }

    /// Value at position `x` (components beyond the dimension are 0).
    pub fn eval(&self, x: &[f64]) -> f64 {
        let mut v = [0.0; 4];
        for (k, xi) in x.iter().take(3).enumerate() {
            v[k] = *xi;
        }
        v[3] = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        eval(&self.node, &v)
    }
}

impl TryFrom<String> for Expr {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        Expr::parse(&s).map_err(|(_, m)| m)
    }
}

impl From<Expr> for String {
    fn from(e: Expr) -> String {
        e.text
    }
}

fn apply(op: Op, a: f64, c: f64) -> f64 {
    let b = |c: bool| if c { 1.0 } else { 0.0 };
    match op {
        Op::Add => a + c,
        Op::Sub => a - c,
        Op::Mul => a * c,
        Op::Div => a / c,
        Op::Pow => a.powf(c),
        Op::Lt => b(a < c),
        Op::Gt => b(a > c),
        Op::Le => b(a <= c),
        Op::Ge => b(a >= c),
    }
}

fn eval(n: &Node, v: &[f64; 4]) -> f64 {
    match n {
        Node::Zero => 0.0,
        Node::Num(x) => *x,
        Node::Var(k) => v[*k],
        Node::Neg(a) => -eval(a, v),
        Node::Bin(op, a, c) => apply(*op, eval(a, v), eval(c, v)),
        Node::Chain(first, rest) => rest
            .iter()
            .fold(eval(first, v), |acc, (op, c)| apply(*op, acc, eval(c, v))),
        Node::Call(f, args) => {
            let a = |k: usize| eval(&args[k], v);
            match f {
                Func::Sin => a(0).sin(),
                Func::Cos => a(0).cos(),
                Func::Tan => a(0).tan(),
                Func::Exp => a(0).exp(),
                Func::Log => a(0).ln(),
                Func::Sqrt => a(0).sqrt(),
                Func::Abs => a(0).abs(),
                Func::Tanh => a(0).tanh(),
                Func::Min => a(0).min(a(1)),
                Func::Max => a(0).max(a(1)),
                Func::If => {
                    if a(0) != 0.0 {
                        a(1)
                    } else {
                        a(2)
                    }
                }
            }
        }
    }
}

/// Parse state: the text's length (to turn what is left into an offset),
/// the nesting depth, and the first error found by meaning (an unknown
/// name, a wrong arity, too deep a nesting) with its offset.
struct Ctx {
    len: usize,
    depth: usize,
    unknown: Option<(usize, String)>,
}

impl Ctx {
    fn offset(&self, rest: &str) -> usize {
        self.len - rest.len()
    }

    fn note(&mut self, rest: &str, msg: String) {
        let at = self.offset(rest);
        self.unknown.get_or_insert((at, msg));
    }
}

/// Runs `f` one nesting level deeper; past [`MAX_DEPTH`] parsing stops
/// with an error at `i`.
fn nested<'a>(
    i: &'a str,
    c: &mut Ctx,
    f: impl FnOnce(&'a str, &mut Ctx) -> IResult<&'a str, Node>,
) -> IResult<&'a str, Node> {
    if c.depth >= MAX_DEPTH {
        c.unknown = Some((c.offset(i), format!("nesting deeper than {MAX_DEPTH} in expression")));
        return Err(nom::Err::Failure(nom::error::Error::new(
            i,
            nom::error::ErrorKind::TooLarge,
        )));
    }
    c.depth += 1;
    let out = f(i, c);
    c.depth -= 1;
    out
}

/// `first (op next)*` as one flat chain.
fn chain<'a>(
    i: &'a str,
    c: &mut Ctx,
    ops: (char, Op, char, Op),
    next: fn(&'a str, &mut Ctx) -> IResult<&'a str, Node>,
) -> IResult<&'a str, Node> {
    let (mut i, first) = next(i, c)?;
    let mut rest = Vec::new();
    loop {
        let Ok((r, op)) = ws(alt((char(ops.0), char(ops.2)))).parse(i) else {
            break;
        };
        let (r, rhs) = next(r, c)?;
        rest.push((if op == ops.0 { ops.1 } else { ops.3 }, rhs));
        i = r;
    }
    if rest.is_empty() {
        return Ok((i, first));
    }
    Ok((i, Node::Chain(Box::new(first), rest)))
}

fn ws<'a, O>(
    inner: impl Parser<&'a str, Output = O, Error = nom::error::Error<&'a str>>,
) -> impl Parser<&'a str, Output = O, Error = nom::error::Error<&'a str>> {
    delimited(multispace0, inner, multispace0)
}

fn number(i: &str) -> IResult<&str, f64> {
    let digits = || take_while1(|c: char| c.is_ascii_digit());
    let mantissa = alt((
        recognize((digits(), opt(pair(char('.'), opt(digits()))))),
        recognize((char('.'), digits())),
    ));
    let exponent = recognize((alt((char('e'), char('E'))), opt(alt((char('+'), char('-')))), digits()));
    map(recognize(pair(mantissa, opt(exponent))), |s: &str| {
        s.parse().unwrap_or(f64::NAN)
    })
    .parse(i)
}

fn name(i: &str) -> IResult<&str, &str> {
    recognize(pair(
        take_while1(|c: char| c.is_ascii_alphabetic() || c == '_'),
        nom::bytes::complete::take_while(|c: char| c.is_ascii_alphanumeric() || c == '_'),
    ))
    .parse(i)
}

fn expr<'a>(i: &'a str, u: &mut Ctx) -> IResult<&'a str, Node> {
    let (i, a) = sum(i, u)?;
    let cmp = ws(alt((tag("<="), tag(">="), tag("<"), tag(">")))).parse(i);
    match cmp {
        Ok((i, op)) => {
            let (i, c) = sum(i, u)?;
            let op = match op {
                "<=" => Op::Le,
                ">=" => Op::Ge,
                "<" => Op::Lt,
                _ => Op::Gt,
            };
            Ok((i, Node::Bin(op, Box::new(a), Box::new(c))))
        }
        Err(_) => Ok((i, a)),
    }
}

fn sum<'a>(i: &'a str, u: &mut Ctx) -> IResult<&'a str, Node> {
    chain(i, u, ('+', Op::Add, '-', Op::Sub), term)
}

fn term<'a>(i: &'a str, u: &mut Ctx) -> IResult<&'a str, Node> {
    chain(i, u, ('*', Op::Mul, '/', Op::Div), unary)
}

fn power<'a>(i: &'a str, u: &mut Ctx) -> IResult<&'a str, Node> {
    let (i, base) = atom(i, u)?;
    match ws(char('^')).parse(i) {
        Ok((r, _)) => {
            let (r, exp) = nested(r, u, unary)?;
            Ok((r, Node::Bin(Op::Pow, Box::new(base), Box::new(exp))))
        }
        Err(_) => Ok((i, base)),
    }
}

fn unary<'a>(i: &'a str, u: &mut Ctx) -> IResult<&'a str, Node> {
    if let Ok((r, _)) = ws(char('-')).parse(i) {
        let (r, a) = nested(r, u, unary)?;
        return Ok((r, Node::Neg(Box::new(a))));
    }
    power(i, u)
}

fn atom<'a>(i: &'a str, u: &mut Ctx) -> IResult<&'a str, Node> {
    let (i, _) = multispace0(i)?;
    if let Ok((r, x)) = number(i) {
        return Ok((multispace0(r)?.0, Node::Num(x)));
    }
    if let Ok((r, _)) = char::<_, nom::error::Error<&str>>('(').parse(i) {
        let (r, inner) = nested(r, u, expr)?;
        let (r, _) = ws(char(')')).parse(r)?;
        return Ok((r, inner));
    }
    let (r, word) = name(i)?;
    if let Ok((r2, _)) = preceded(multispace0, char::<_, nom::error::Error<&str>>('(')).parse(r) {
        let mut args = Vec::new();
        let mut rest = r2;
        loop {
            let (r3, a) = nested(rest, u, expr)?;
            args.push(a);
            if let Ok((r4, _)) = ws(char::<_, nom::error::Error<&str>>(',')).parse(r3) {
                rest = r4;
                continue;
            }
            let (r4, _) = ws(char(')')).parse(r3)?;
            rest = r4;
            break;
        }
        let Some(&(_, f, arity)) = FUNCS.iter().find(|(n, _, _)| *n == word) else {
            u.note(
                i,
                format!(
                    "unknown function `{word}`; known: {}",
                    FUNCS.iter().map(|f| f.0).collect::<Vec<_>>().join(", ")
                ),
            );
            return Ok((rest, Node::Zero));
        };
        if args.len() != arity {
            u.note(
                i,
                format!(
                    "`{word}` takes {arity} argument{}, found {}",
                    if arity == 1 { "" } else { "s" },
                    args.len()
                ),
            );
        }
        return Ok((rest, Node::Call(f, args)));
    }
    let node = match word {
        "pi" => Node::Num(std::f64::consts::PI),
        w => match VARS.iter().position(|v| *v == w) {
            Some(k) => Node::Var(k),
            None => {
                u.note(i, format!("unknown variable `{w}`; expressions know x, y, z, r and pi"));
                Node::Zero
            }
        },
    };
    Ok((multispace0(r)?.0, node))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(s: &str, x: &[f64]) -> f64 {
        Expr::parse(s).unwrap_or_else(|e| panic!("{s}: {e:?}")).eval(x)
    }

    #[test]
    fn arithmetic_precedence_functions_and_variables() {
        assert_eq!(ev("1 + 2*3", &[]), 7.0);
        assert_eq!(ev("(1 + 2)*3", &[]), 9.0);
        assert_eq!(ev("2^3^2", &[]), 512.0);
        assert_eq!(ev("-2^2", &[]), -4.0);
        assert_eq!(ev("10/4/5", &[]), 0.5);
        assert_eq!(ev("x + 2*y - z", &[1.0, 2.0, 3.0]), 2.0);
        assert!((ev("r", &[3.0, 4.0]) - 5.0).abs() < 1e-15);
        assert!((ev("sin(pi/2) + exp(0) + sqrt(16) + abs(-1)", &[]) - 7.0).abs() < 1e-15);
        assert_eq!(ev("if(x < 0.5, 1, 2)", &[0.2]), 1.0);
        assert_eq!(ev("if(x < 0.5, 1, 2)", &[0.7]), 2.0);
        assert_eq!(ev("max(x, 1e-3)", &[0.0]), 1e-3);
        assert_eq!(ev("1.5e2", &[]), 150.0);
    }

    #[test]
    fn errors_name_the_problem() {
        assert!(Expr::parse("foo(1)").unwrap_err().1.contains("unknown function `foo`"));
        assert!(Expr::parse("w + 1").unwrap_err().1.contains("unknown variable `w`"));
        assert!(Expr::parse("min(1)").unwrap_err().1.contains("takes 2 arguments"));
        assert!(Expr::parse("1 + ").is_err());
        assert!(Expr::parse("(1").is_err());
        assert!(Expr::parse("1 2").unwrap_err().1.contains("unexpected `2`"));
    }

    #[test]
    fn serialises_as_its_text() {
        let e = Expr::parse("0.01*sin(4*pi*x)").unwrap();
        let ron = ron::to_string(&e).unwrap();
        assert_eq!(ron, "\"0.01*sin(4*pi*x)\"");
        let back: Expr = ron::from_str(&ron).unwrap();
        assert_eq!(back.eval(&[0.125]), e.eval(&[0.125]));
    }
}
