//! Frames: sequences on the command line (`--frames 1-120x2`), output names with `####`
//! padding, and the small expressions a scene file may give a container's cache frame
//! (`frame = "frame * 2 + 10"`).

/// An inclusive range of frames with a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    /// First frame.
    pub first: i32,
    /// Last frame (inclusive; reached only if on the step).
    pub last: i32,
    /// Step (≥ 1).
    pub step: i32,
}

impl FrameRange {
    /// Parses `N`, `A-B` or `A-B xS` (e.g. `1-120`, `1-120x2`, `-10--1`).
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad =
            || format!("`{text}` is not a frame range: use N, A-B or A-BxSTEP (e.g. 1-120x2)");
        let (range, step) = match text.split_once(['x', 'X']) {
            Some((r, s)) => (r, s.trim().parse::<i32>().map_err(|_| bad())?),
            None => (text, 1),
        };
        let range = range.trim();
        // the separator is a '-' that is not a sign: not at the start, not right after another '-'
        let split = range
            .char_indices()
            .skip(1)
            .find(|&(i, c)| c == '-' && !range[..i].ends_with('-'))
            .map(|(i, _)| i);
        let (first, last) = match split {
            Some(i) => (
                range[..i].trim().parse::<i32>().map_err(|_| bad())?,
                range[i + 1..].trim().parse::<i32>().map_err(|_| bad())?,
            ),
            None => {
                let n = range.parse::<i32>().map_err(|_| bad())?;
                (n, n)
            }
        };
        if step < 1 {
            return Err(format!("`{text}`: the step must be at least 1"));
        }
        if last < first {
            return Err(format!("`{text}`: the last frame comes before the first"));
        }
        Ok(Self { first, last, step })
    }

    /// The frames in order.
    pub fn frames(&self) -> impl Iterator<Item = i32> {
        (self.first..=self.last).step_by(self.step as usize)
    }

    /// How many frames.
    pub fn len(&self) -> usize {
        ((self.last - self.first) / self.step + 1) as usize
    }

    /// Whether the range holds no frames (never, once parsed).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Whether `pattern` has a run of `#` to number frames.
pub fn has_frame_pattern(pattern: &str) -> bool {
    pattern.contains('#')
}

/// Replaces the last run of `#` in `pattern` by `frame`, zero-padded to the run's length
/// (`frame.####.exr`, 7 → `frame.0007.exr`; a negative frame keeps its sign: `-007`).
pub fn substitute_frame(pattern: &str, frame: i32) -> String {
    let Some(end) = pattern.rfind('#') else {
        return pattern.to_owned();
    };
    let start = pattern[..end].trim_end_matches('#').len();
    let width = end + 1 - start;
    let number = if frame < 0 {
        format!(
            "-{:0width$}",
            -i64::from(frame),
            width = width.saturating_sub(1)
        )
    } else {
        format!("{frame:0width$}")
    };
    format!("{}{}{}", &pattern[..start], number, &pattern[end + 1..])
}

/// A container's cache frame: a number, or an expression of `frame` (the frame being rendered)
/// with numbers, `+ − * /`, unary minus and parentheses.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum FrameExpr {
    /// A fixed frame.
    Number(f64),
    /// An expression such as `"frame"`, `"frame + 10"`, `"(frame - 1) / 2"`.
    Expression(String),
}

impl FrameExpr {
    /// The frame it names when rendering `frame`.
    pub fn eval(&self, frame: f64) -> Result<f64, String> {
        match self {
            Self::Number(n) => Ok(*n),
            Self::Expression(text) => {
                let mut p = Parser {
                    tokens: tokenize(text)?,
                    at: 0,
                    frame,
                };
                let v = p.sum()?;
                if p.at != p.tokens.len() {
                    return Err(format!("`{text}`: unexpected text after the expression"));
                }
                if !v.is_finite() {
                    return Err(format!("`{text}` is not a finite frame at frame {frame}"));
                }
                Ok(v)
            }
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Token {
    Number(f64),
    Frame,
    Op(char),
}

fn tokenize(text: &str) -> Result<Vec<Token>, String> {
    let mut tokens = Vec::new();
    let mut chars = text.char_indices().peekable();
    while let Some(&(i, c)) = chars.peek() {
        match c {
            ' ' | '\t' => {
                chars.next();
            }
            '+' | '-' | '*' | '/' | '(' | ')' => {
                tokens.push(Token::Op(c));
                chars.next();
            }
            '0'..='9' | '.' => {
                let mut end = i;
                while let Some(&(j, d)) = chars.peek() {
                    if d.is_ascii_digit() || d == '.' {
                        end = j + d.len_utf8();
                        chars.next();
                    } else {
                        break;
                    }
                }
                let n = text[i..end]
                    .parse()
                    .map_err(|_| format!("`{}` is not a number", &text[i..end]))?;
                tokens.push(Token::Number(n));
            }
            _ if text[i..].starts_with("frame") => {
                tokens.push(Token::Frame);
                for _ in 0..5 {
                    chars.next();
                }
            }
            _ => {
                return Err(format!(
                    "`{text}`: unexpected `{c}` (use numbers, `frame`, + - * / and parentheses)"
                ));
            }
        }
    }
    Ok(tokens)
}

struct Parser {
    tokens: Vec<Token>,
    at: usize,
    frame: f64,
}

impl Parser {
    fn peek(&self) -> Option<Token> {
        self.tokens.get(self.at).copied()
    }

    fn sum(&mut self) -> Result<f64, String> {
        let mut v = self.product()?;
        while let Some(Token::Op(op @ ('+' | '-'))) = self.peek() {
            self.at += 1;
            let r = self.product()?;
            v = if op == '+' { v + r } else { v - r };
        }
        Ok(v)
    }

    fn product(&mut self) -> Result<f64, String> {
        let mut v = self.unary()?;
        while let Some(Token::Op(op @ ('*' | '/'))) = self.peek() {
            self.at += 1;
            let r = self.unary()?;
            v = if op == '*' { v * r } else { v / r };
        }
        Ok(v)
    }

    fn unary(&mut self) -> Result<f64, String> {
        match self.peek() {
            Some(Token::Op('-')) => {
                self.at += 1;
                Ok(-self.unary()?)
            }
            Some(Token::Number(n)) => {
                self.at += 1;
                Ok(n)
            }
            Some(Token::Frame) => {
                self.at += 1;
                Ok(self.frame)
            }
            Some(Token::Op('(')) => {
                self.at += 1;
                let v = self.sum()?;
                if self.peek() != Some(Token::Op(')')) {
                    return Err("a `(` is not closed".into());
                }
                self.at += 1;
                Ok(v)
            }
            _ => Err("the expression ends early or has two operators in a row".into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges() {
        assert_eq!(
            FrameRange::parse("1-120").unwrap(),
            FrameRange {
                first: 1,
                last: 120,
                step: 1
            }
        );
        let r = FrameRange::parse("1-10x3").unwrap();
        assert_eq!(r.frames().collect::<Vec<_>>(), [1, 4, 7, 10]);
        assert_eq!(r.len(), 4);
        assert_eq!(
            FrameRange::parse("7").unwrap().frames().collect::<Vec<_>>(),
            [7]
        );
        assert_eq!(
            FrameRange::parse("-3--1")
                .unwrap()
                .frames()
                .collect::<Vec<_>>(),
            [-3, -2, -1]
        );
        for bad in ["", "a-b", "5-1", "1-5x0", "1-"] {
            assert!(FrameRange::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn hash_padding() {
        assert_eq!(
            substitute_frame("out/frame.####.exr", 7),
            "out/frame.0007.exr"
        );
        assert_eq!(substitute_frame("f#.png", 123), "f123.png");
        assert_eq!(substitute_frame("f.###.png", -7), "f.-07.png");
        assert_eq!(substitute_frame("plain.png", 3), "plain.png");
    }

    #[test]
    fn frame_expressions() {
        let e = |s: &str, f| FrameExpr::Expression(s.into()).eval(f);
        assert_eq!(e("frame", 12.0), Ok(12.0));
        assert_eq!(e("frame * 2 + 10", 3.0), Ok(16.0));
        assert_eq!(e("(frame - 1) / 2", 5.0), Ok(2.0));
        assert_eq!(e("-frame + 1.5", 1.0), Ok(0.5));
        assert_eq!(FrameExpr::Number(4.0).eval(99.0), Ok(4.0));
        for bad in ["frame +", "frame ** 2", "(frame", "frames", "1 / 0", "x"] {
            assert!(e(bad, 1.0).is_err(), "{bad}");
        }
    }
}
