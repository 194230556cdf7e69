//! The tokenizer: the MEL subset of Maya ASCII files, cut into statements.
//!
//! A statement is every token up to a `;` outside parentheses and braces. Tokens are bare words
//! (command names, flags, numbers, `yes`/`no`, ...), double-quoted strings with their escapes
//! resolved, and the punctuation `( ) { } ,`. `//` and `/* */` comments and backslash-newline
//! line continuations are skipped. A string must close on the line it opens (after continuations):
//! an unbalanced quote is reported at the line of the quote, not somewhere much later.

/// One token and the line it starts on (1-based).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Token {
    /// What the token is.
    pub tok: Tok,
    /// Its line in the file.
    pub line: usize,
}

/// The kinds of token.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Tok {
    /// A bare word: command, flag, number, keyword or unquoted name.
    Word(String),
    /// A double-quoted string, escapes resolved.
    Str(String),
    /// One of `( ) { } , ;` (`;` only inside parentheses or braces).
    Punct(u8),
}

/// A statement: its tokens and the line of the first one.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Statement {
    /// Line of the first token.
    pub line: usize,
    /// The tokens, without the final `;`.
    pub tokens: Vec<Token>,
}

/// A tokenizer error: the line and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SyntaxError {
    /// Where it is.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// Cuts a file's text into statements, one at a time.
pub(crate) struct Lexer<'a> {
    src: &'a str,
    pos: usize,
    line: usize,
}

fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

fn ends_word(b: u8) -> bool {
    is_space(b) || matches!(b, b'\n' | b';' | b'"' | b'(' | b')' | b'{' | b'}' | b',')
}

impl<'a> Lexer<'a> {
    /// A tokenizer at the start of `src`.
    pub(crate) fn new(src: &'a str) -> Self {
        Self {
            src,
            pos: 0,
            line: 1,
        }
    }

    fn byte(&self, at: usize) -> Option<u8> {
        self.src.as_bytes().get(at).copied()
    }

    /// The length of a backslash-newline continuation at `at` (0 when there is none).
    fn continuation(&self, at: usize) -> usize {
        match (self.byte(at), self.byte(at + 1), self.byte(at + 2)) {
            (Some(b'\\'), Some(b'\n'), _) => 2,
            (Some(b'\\'), Some(b'\r'), Some(b'\n')) => 3,
            _ => 0,
        }
    }

    /// The next statement, `None` at the end of the text.
    pub(crate) fn next_statement(&mut self) -> Result<Option<Statement>, SyntaxError> {
        let mut tokens: Vec<Token> = Vec::new();
        // open brackets: the byte and its line
        let mut open: Vec<(u8, usize)> = Vec::new();
        loop {
            let Some(b) = self.byte(self.pos) else {
                if let Some(&(c, line)) = open.last() {
                    return Err(SyntaxError {
                        line,
                        message: format!(
                            "unbalanced `{}`: it is never closed before the end of the file",
                            c as char
                        ),
                    });
                }
                return match tokens.first() {
                    None => Ok(None),
                    Some(first) => Err(SyntaxError {
                        line: first.line,
                        message: "unterminated statement: no `;` before the end of the file".into(),
                    }),
                };
            };
            match b {
                b'\n' => {
                    self.line += 1;
                    self.pos += 1;
                }
                _ if is_space(b) => self.pos += 1,
                b'\\' if self.continuation(self.pos) > 0 => {
                    self.pos += self.continuation(self.pos);
                    self.line += 1;
                }
                b'/' if self.byte(self.pos + 1) == Some(b'/') => {
                    while let Some(c) = self.byte(self.pos) {
                        if c == b'\n' {
                            break;
                        }
                        self.pos += 1;
                    }
                }
                b'/' if self.byte(self.pos + 1) == Some(b'*') => self.block_comment()?,
                b';' => {
                    self.pos += 1;
                    if open.is_empty() {
                        if let Some(first) = tokens.first() {
                            return Ok(Some(Statement {
                                line: first.line,
                                tokens,
                            }));
                        }
                    } else {
                        tokens.push(self.punct(b';'));
                    }
                }
                b'"' => {
                    let line = self.line;
                    let s = self.string()?;
                    tokens.push(Token {
                        tok: Tok::Str(s),
                        line,
                    });
                }
                b'(' | b'{' => {
                    open.push((b, self.line));
                    tokens.push(self.punct(b));
                    self.pos += 1;
                }
                b')' | b'}' => {
                    let expected = if b == b')' { b'(' } else { b'{' };
                    match open.pop() {
                        Some((c, _)) if c == expected => {}
                        Some((c, line)) => {
                            return Err(SyntaxError {
                                line: self.line,
                                message: format!(
                                    "unbalanced `{}`: the `{}` opened at line {line} is not closed",
                                    b as char, c as char
                                ),
                            });
                        }
                        None => {
                            return Err(SyntaxError {
                                line: self.line,
                                message: format!("unbalanced `{}`: nothing to close", b as char),
                            });
                        }
                    }
                    tokens.push(self.punct(b));
                    self.pos += 1;
                }
                b',' => {
                    tokens.push(self.punct(b));
                    self.pos += 1;
                }
                _ => {
                    let line = self.line;
                    let word = self.word();
                    tokens.push(Token {
                        tok: Tok::Word(word),
                        line,
                    });
                }
            }
        }
    }

    fn punct(&self, b: u8) -> Token {
        Token {
            tok: Tok::Punct(b),
            line: self.line,
        }
    }

    fn block_comment(&mut self) -> Result<(), SyntaxError> {
        let line = self.line;
        self.pos += 2;
        loop {
            match self.byte(self.pos) {
                None => {
                    return Err(SyntaxError {
                        line,
                        message: "unterminated `/*` comment".into(),
                    });
                }
                Some(b'*') if self.byte(self.pos + 1) == Some(b'/') => {
                    self.pos += 2;
                    return Ok(());
                }
                Some(b'\n') => {
                    self.line += 1;
                    self.pos += 1;
                }
                Some(_) => self.pos += 1,
            }
        }
    }

    fn word(&mut self) -> String {
        let start = self.pos;
        while let Some(b) = self.byte(self.pos) {
            if ends_word(b)
                || (b == b'/' && matches!(self.byte(self.pos + 1), Some(b'/' | b'*')))
                || self.continuation(self.pos) > 0
            {
                break;
            }
            self.pos += 1;
        }
        // every stop is at an ASCII byte or the end, so both ends are char boundaries
        self.src.get(start..self.pos).unwrap_or_default().to_owned()
    }

    /// A string from its opening quote; leaves `pos` after the closing quote.
    fn string(&mut self) -> Result<String, SyntaxError> {
        let open_line = self.line;
        let unterminated = |why: &str| SyntaxError {
            line: open_line,
            message: format!("unterminated string: the `\"` opened here {why}"),
        };
        self.pos += 1;
        let mut out = String::new();
        let mut run = self.pos;
        loop {
            let Some(b) = self.byte(self.pos) else {
                return Err(unterminated("is never closed"));
            };
            match b {
                b'"' => {
                    out.push_str(self.src.get(run..self.pos).unwrap_or_default());
                    self.pos += 1;
                    return Ok(out);
                }
                b'\n' => return Err(unterminated("is not closed on its line")),
                b'\\' => {
                    out.push_str(self.src.get(run..self.pos).unwrap_or_default());
                    let skip = self.continuation(self.pos);
                    if skip > 0 {
                        self.pos += skip;
                        self.line += 1;
                        run = self.pos;
                        continue;
                    }
                    let escaped = match self.byte(self.pos + 1) {
                        None => return Err(unterminated("is never closed")),
                        Some(b'n') => Some('\n'),
                        Some(b't') => Some('\t'),
                        Some(b'r') => Some('\r'),
                        Some(b'"') => Some('"'),
                        Some(b'\\') => Some('\\'),
                        // any other character stands for itself (it joins the next run)
                        Some(_) => None,
                    };
                    match escaped {
                        Some(c) => {
                            out.push(c);
                            self.pos += 2;
                        }
                        None => self.pos += 1,
                    }
                    run = self.pos;
                }
                _ => self.pos += 1,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(src: &str) -> Result<Vec<Statement>, SyntaxError> {
        let mut lexer = Lexer::new(src);
        let mut out = Vec::new();
        while let Some(s) = lexer.next_statement()? {
            out.push(s);
        }
        Ok(out)
    }

    fn words(s: &Statement) -> Vec<String> {
        s.tokens
            .iter()
            .map(|t| match &t.tok {
                Tok::Word(w) => w.clone(),
                Tok::Str(s) => format!("<{s}>"),
                Tok::Punct(p) => (*p as char).to_string(),
            })
            .collect()
    }

    #[test]
    fn statements_comments_and_continuations() {
        let src = "// header\nrequires maya \"4.5\";\n/* a\nblock */ setAttr \".t\" -type \"float3\" 1 \\\n 2 3 ;;\nsetAttr \".n\" -type \"string\" (\n\t\"a\\\"b\"\n + \"c\\n\");";
        let s = all(src).unwrap();
        assert_eq!(s.len(), 3);
        assert_eq!(words(&s[0]), ["requires", "maya", "<4.5>"]);
        assert_eq!(s[0].line, 2);
        assert_eq!(s[1].line, 4);
        assert_eq!(
            words(&s[1]),
            ["setAttr", "<.t>", "-type", "<float3>", "1", "2", "3"]
        );
        assert_eq!(s[2].line, 6);
        assert_eq!(
            words(&s[2]),
            [
                "setAttr", "<.n>", "-type", "<string>", "(", "<a\"b>", "+", "<c\n>", ")"
            ]
        );
        // the tokens after the continuation are on line 5
        assert_eq!(s[1].tokens[6].line, 5);
    }

    #[test]
    fn errors_name_the_line() {
        let e = all("a;\nsetAttr \".t\n 1;").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.message.contains("unterminated string"), "{}", e.message);
        let e = all("a;\n\nsetAttr \".t\" 1").unwrap_err();
        assert_eq!(e.line, 3);
        assert!(e.message.contains("unterminated statement"));
        let e = all("a (b;\n").unwrap_err();
        assert_eq!(e.line, 1);
        let e = all("a b);").unwrap_err();
        assert!(e.message.contains("unbalanced"));
        let e = all("a; /* b").unwrap_err();
        assert!(e.message.contains("comment"));
        // a string continued over a line stays one string
        let s = all("a \"x\\\ny\";").unwrap();
        assert_eq!(words(&s[0]), ["a", "<xy>"]);
    }

    #[test]
    fn multibyte_text_is_kept() {
        let s = all("fileInfo \"\u{e9}t\u{e9}\" caf\u{e9};").unwrap();
        assert_eq!(words(&s[0]), ["fileInfo", "<\u{e9}t\u{e9}>", "caf\u{e9}"]);
        let s = all("a \"\\\u{e9}\";").unwrap();
        assert_eq!(words(&s[0]), ["a", "<\u{e9}>"]);
    }
}
