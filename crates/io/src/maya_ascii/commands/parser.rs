//! The statement parser: `createNode`, `setAttr`, `connectAttr`, `addAttr`, … applied to the graph.

use super::*;

pub(super) struct Parser {
    pub(super) scene: RawScene,
    /// The node `setAttr ".x"` applies to.
    pub(super) current: Option<usize>,
}

/// Turns a statement's tokens (after the command word) into arguments: parenthesised string
/// concatenations become one string, brace lists one `Other`, commas vanish.
pub(super) fn arguments(tokens: &[Token]) -> Vec<Arg> {
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(token) = tokens.get(i) {
        i += 1;
        match &token.tok {
            Tok::Word(w) => {
                let flag = w
                    .strip_prefix('-')
                    .filter(|f| f.starts_with(|c: char| c.is_ascii_alphabetic()));
                if let Some(flag) = flag {
                    out.push(Arg::Flag(flag.to_owned()));
                } else if let Some(v) = number(w) {
                    out.push(Arg::Val(Value::Num(v)));
                } else {
                    out.push(Arg::Val(Value::Word(w.clone())));
                }
            }
            Tok::Str(s) => out.push(Arg::Val(Value::Str(s.clone()))),
            Tok::Punct(b'(') | Tok::Punct(b'{') => {
                let (value, used) = group(tokens.get(i - 1..).unwrap_or_default());
                i += used.saturating_sub(1);
                out.push(Arg::Val(value));
            }
            Tok::Punct(_) => {}
        }
    }
    out
}

/// A bracketed group starting at `tokens[0]`: its value and how many tokens it spans.
pub(super) fn group(tokens: &[Token]) -> (Value, usize) {
    let mut depth = 0usize;
    let mut end = tokens.len();
    for (k, t) in tokens.iter().enumerate() {
        match t.tok {
            Tok::Punct(b'(') | Tok::Punct(b'{') => depth += 1,
            Tok::Punct(b')') | Tok::Punct(b'}') => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    end = k + 1;
                    break;
                }
            }
            _ => {}
        }
    }
    let inner = tokens.get(1..end.saturating_sub(1)).unwrap_or_default();
    let is_paren = matches!(tokens.first().map(|t| &t.tok), Some(Tok::Punct(b'(')));
    // ("a" + "b" + ...) → one string; (number) → the number
    if is_paren {
        let mut text = String::new();
        let mut strings = true;
        for (k, t) in inner.iter().enumerate() {
            match &t.tok {
                Tok::Str(s) if k % 2 == 0 => text.push_str(s),
                Tok::Word(w) if k % 2 == 1 && w == "+" => {}
                _ => strings = false,
            }
        }
        if strings && inner.len() % 2 == 1 {
            return (Value::Str(text), end);
        }
        if let [
            Token {
                tok: Tok::Word(w), ..
            },
        ] = inner
            && let Some(v) = number(w)
        {
            return (Value::Num(v), end);
        }
    }
    let text: Vec<String> = tokens
        .get(..end)
        .unwrap_or(tokens)
        .iter()
        .map(|t| match &t.tok {
            Tok::Word(w) => w.clone(),
            Tok::Str(s) => format!("{s:?}"),
            Tok::Punct(p) => (*p as char).to_string(),
        })
        .collect();
    (Value::Other(text.join(" ")), end)
}

/// A MEL number: digits, signs, `.` and exponents only (no `inf`/`nan`), finite.
pub(crate) fn number(w: &str) -> Option<f64> {
    if !w.bytes().any(|b| b.is_ascii_digit())
        || !w
            .bytes()
            .all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E'))
    {
        return None;
    }
    w.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Flag `name` (short or long) is in `names`.
pub(super) fn is(flag: &str, names: &[&str]) -> bool {
    names.contains(&flag)
}

impl Parser {
    pub(super) fn skip(&mut self, line: usize, what: impl Into<String>, reason: impl Into<String>) {
        self.scene.skipped.push(Skipped {
            line,
            what: what.into(),
            reason: reason.into(),
        });
    }

    pub(super) fn statement(&mut self, statement: Statement) {
        let line = statement.line;
        let Some((first, rest)) = statement.tokens.split_first() else {
            return;
        };
        let command = match &first.tok {
            Tok::Word(w) => w.clone(),
            other => {
                self.skip(
                    line,
                    format!("statement starting with {other:?}"),
                    "not a command",
                );
                return;
            }
        };
        let args = arguments(rest);
        match command.as_str() {
            "requires" => self.requires(&args),
            "fileInfo" => {
                let texts: Vec<&str> = values(&args).filter_map(Value::text).collect();
                if let [key, value, ..] = texts[..] {
                    self.scene
                        .file_info
                        .push((key.to_owned(), value.to_owned()));
                }
            }
            "currentUnit" => self.current_unit(line, &args),
            "createNode" => self.create_node(line, &args),
            "select" => self.select(line, &args),
            "setAttr" => self.set_attr(line, args),
            "addAttr" => self.add_attr(&args),
            "connectAttr" => {
                let plugs: Vec<&str> = args
                    .iter()
                    .filter_map(|a| match a {
                        Arg::Val(Value::Str(s)) => Some(s.as_str()),
                        _ => None,
                    })
                    .collect();
                match plugs[..] {
                    [source, destination, ..] => {
                        self.scene.connections.push(RawConnection {
                            line,
                            source: source.to_owned(),
                            destination: destination.to_owned(),
                        });
                    }
                    _ => self.skip(line, "connectAttr", "needs two plugs"),
                }
            }
            "disconnectAttr" => {
                let plugs: Vec<&str> = values(&args).filter_map(Value::text).collect();
                if let [source, destination, ..] = plugs[..] {
                    self.scene
                        .connections
                        .retain(|c| !(c.source == source && c.destination == destination));
                }
            }
            "parent" => self.parent(line, &args),
            "file" => {
                let target = values(&args)
                    .filter_map(Value::text)
                    .last()
                    .map(str::to_owned);
                let reference = args.iter().any(|a| {
                    matches!(a, Arg::Flag(f) if is(f, &["r", "reference", "rdi", "referenceDepthInfo"]))
                });
                if reference {
                    self.skip(
                        line,
                        format!("file reference {}", target.unwrap_or_default()),
                        "referenced files are not loaded",
                    );
                } else {
                    self.skip(line, "file", "only file references matter in .ma files");
                }
            }
            // `relationship "link" LINKER OBJECT LIGHT` (and "ignore"): the light linker's
            // entries written as a command, kept as the connections Maya also writes them as
            "relationship" => self.relationship(line, &args),
            // bookkeeping nimbus has no use for
            "lockNode" | "dataStructure" | "rename" | "applyMelCommand" => {}
            other => self.skip(line, other.to_owned(), "unknown command (not run)"),
        }
    }

    /// A light linker's `link` or `ignore` relationship, as the pair of connections into a
    /// fresh entry of its `lnk` (`ign`) array that `connectAttr` writes it as.
    fn relationship(&mut self, line: usize, args: &[Arg]) {
        let words: Vec<&str> = values(args).filter_map(Value::text).collect();
        let (light_attr, object_attr, array) = match words.first() {
            Some(&"link") => ("llnk", "olnk", "lnk"),
            Some(&"ignore") => ("lli", "oli", "ign"),
            // shadow linking and the rest: nimbus links lights, not shadows
            _ => return,
        };
        let [_, linker, object, light, ..] = words[..] else {
            self.skip(
                line,
                "relationship",
                "needs a linker, an object and a light",
            );
            return;
        };
        // past any index a file's connectAttr uses
        let entry = 1_000_000 + self.scene.connections.len();
        let linker = linker.split('.').next().unwrap_or(linker);
        for (from, attr) in [(light, light_attr), (object, object_attr)] {
            self.scene.connections.push(RawConnection {
                line,
                source: from.to_owned(),
                destination: format!("{linker}.{array}[{entry}].{attr}"),
            });
        }
    }

    pub(super) fn requires(&mut self, args: &[Arg]) {
        let mut rest = args.iter().peekable();
        let mut positional = Vec::new();
        while let Some(arg) = rest.next() {
            match arg {
                // flags with a value: -nodeType, -dataType
                Arg::Flag(_) => {
                    rest.next();
                }
                Arg::Val(v) => positional.extend(v.text().map(str::to_owned)),
            }
        }
        match positional.as_slice() {
            [product, version, ..] if product == "maya" => {
                self.scene.maya_version = Some(version.clone());
            }
            [plugin, version, ..] => self.scene.plugins.push((plugin.clone(), version.clone())),
            _ => {}
        }
    }

    pub(super) fn current_unit(&mut self, line: usize, args: &[Arg]) {
        let mut it = args.iter();
        while let Some(arg) = it.next() {
            let Arg::Flag(flag) = arg else { continue };
            let Some(value) = it.next().and_then(|a| match a {
                Arg::Val(v) => v.text().map(str::to_owned),
                Arg::Flag(_) => None,
            }) else {
                continue;
            };
            let ok = if is(flag, &["l", "linear"]) {
                self.scene.units.set_linear(&value)
            } else if is(flag, &["a", "angle"]) {
                self.scene.units.set_angle(&value)
            } else if is(flag, &["t", "time"]) {
                self.scene.units.time = value.clone();
                true
            } else {
                true
            };
            if !ok {
                self.skip(
                    line,
                    format!("currentUnit -{flag} {value}"),
                    "unknown unit: the default is kept",
                );
            }
        }
    }

    /// The node a name refers to: the last created with that short name whose parents match the
    /// rest of the DAG path.
    pub(crate) fn resolve(&self, name: &str) -> Option<usize> {
        resolve(&self.scene, name)
    }

    pub(super) fn add_node(
        &mut self,
        name: String,
        type_name: String,
        line: usize,
        created: bool,
    ) -> usize {
        let kind = if created {
            kind_of(&type_name)
        } else if name == "time1" {
            Kind::Time
        } else {
            Kind::Other
        };
        let index = self.scene.nodes.len();
        self.scene
            .by_name
            .entry(short_name(&name).to_owned())
            .or_default()
            .push(index);
        self.scene.nodes.push(RawNode {
            name,
            type_name,
            kind,
            parent: None,
            line,
            attrs: Vec::new(),
            custom: Vec::new(),
        });
        index
    }

    pub(super) fn create_node(&mut self, line: usize, args: &[Arg]) {
        let (mut type_name, mut name, mut parent) = (None, None, None);
        let mut it = args.iter();
        while let Some(arg) = it.next() {
            match arg {
                Arg::Flag(f) if is(f, &["n", "name", "p", "parent"]) => {
                    let value = match it.next() {
                        Some(Arg::Val(v)) => v.text().map(str::to_owned),
                        _ => None,
                    };
                    if is(f, &["n", "name"]) {
                        name = value;
                    } else {
                        parent = value;
                    }
                }
                Arg::Flag(_) => {}
                Arg::Val(v) => {
                    if type_name.is_none() {
                        type_name = v.text().map(str::to_owned);
                    }
                }
            }
        }
        let Some(type_name) = type_name else {
            self.skip(line, "createNode", "no node type");
            self.current = None;
            return;
        };
        let name = name
            .map(|n| n.trim_start_matches(':').to_owned())
            .unwrap_or_else(|| format!("{type_name}#{line}"));
        let index = self.add_node(name.clone(), type_name.clone(), line, true);
        if let Some(parent) = parent {
            match self.resolve(&parent).filter(|&p| p != index) {
                Some(p) => {
                    if let Some(node) = self.scene.nodes.get_mut(index) {
                        node.parent = Some(p);
                    }
                }
                None => self.skip(
                    line,
                    format!("createNode {type_name} \"{name}\" -p \"{parent}\""),
                    "parent not found: the node is placed at the world",
                ),
            }
        }
        if self
            .scene
            .nodes
            .get(index)
            .is_some_and(|n| n.kind == Kind::Other)
        {
            self.skip(
                line,
                format!("createNode {type_name} \"{name}\""),
                skip_reason(&type_name),
            );
        }
        self.current = Some(index);
    }

    /// The node named `name`, made as a default node when the file never creates it.
    pub(super) fn node_named(&mut self, name: &str, line: usize) -> usize {
        match self.resolve(name) {
            Some(index) => index,
            None => self.add_node(
                name.trim_start_matches(':').to_owned(),
                String::new(),
                line,
                false,
            ),
        }
    }

    pub(super) fn select(&mut self, line: usize, args: &[Arg]) {
        let name = values(args)
            .filter_map(Value::text)
            .last()
            .map(str::to_owned);
        self.current = name.map(|n| self.node_named(&n, line));
    }

    pub(super) fn set_attr(&mut self, line: usize, args: Vec<Arg>) {
        let mut ty = None;
        let mut plug: Option<String> = None;
        let mut values = Vec::new();
        let mut it = args.into_iter().peekable();
        while let Some(arg) = it.next() {
            match arg {
                Arg::Flag(f) => {
                    if is(&f, &["type", "typ"]) {
                        if let Some(Arg::Val(v)) = it.next() {
                            ty = v.text().map(str::to_owned);
                        }
                    } else if is(
                        &f,
                        &[
                            "s",
                            "size",
                            "k",
                            "keyable",
                            "l",
                            "lock",
                            "cb",
                            "channelBox",
                            "ca",
                            "caching",
                            "ch",
                            "capacityHint",
                        ],
                    ) {
                        // the flag's value (a size hint is never used to allocate)
                        if matches!(it.peek(), Some(Arg::Val(_))) {
                            it.next();
                        }
                    }
                }
                Arg::Val(v) => {
                    if plug.is_none() {
                        match v.text() {
                            Some(t) => plug = Some(t.to_owned()),
                            None => {
                                self.skip(line, "setAttr", "no attribute name");
                                return;
                            }
                        }
                    } else {
                        values.push(v);
                    }
                }
            }
        }
        let Some(plug) = plug else {
            self.skip(line, "setAttr", "no attribute name");
            return;
        };
        let (node, attr) = match plug.strip_prefix('.') {
            Some(attr) => match self.current {
                Some(node) => (node, attr.to_owned()),
                None => {
                    self.skip(line, format!("setAttr \"{plug}\""), "no current node");
                    return;
                }
            },
            None => match split_plug(&plug) {
                Some((node, attr)) => (self.node_named(node, line), attr.to_owned()),
                None => {
                    self.skip(
                        line,
                        format!("setAttr \"{plug}\""),
                        "not a node.attribute plug",
                    );
                    return;
                }
            },
        };
        let radians_per_angle_unit = self.scene.units.radians_per_angle_unit();
        let Some(n) = self.scene.nodes.get_mut(node) else {
            return;
        };
        // keep what nimbus may read; drop the rest (meshes and the like can be large)
        let keep = match n.kind {
            Kind::Other => {
                let first = attr.split(['.', '[']).next().unwrap_or_default();
                TRANSFORM_ATTRS.contains(&first) && values.len() <= 16
            }
            _ => true,
        };
        if keep {
            n.attrs.push(SetAttr {
                line,
                attr,
                ty,
                values,
                radians_per_angle_unit,
                origin: None,
            });
        }
    }

    pub(super) fn add_attr(&mut self, args: &[Arg]) {
        let Some(node) = self.current else { return };
        let mut names = Vec::new();
        let mut it = args.iter();
        while let Some(arg) = it.next() {
            if let Arg::Flag(f) = arg
                && is(f, &["sn", "shortName", "ln", "longName"])
                && let Some(Arg::Val(v)) = it.next()
                && let Some(t) = v.text()
            {
                names.push(t.to_owned());
            }
        }
        if let Some(n) = self.scene.nodes.get_mut(node) {
            n.custom.extend(names);
        }
    }

    pub(super) fn parent(&mut self, line: usize, args: &[Arg]) {
        let world = args
            .iter()
            .any(|a| matches!(a, Arg::Flag(f) if is(f, &["w", "world"])));
        let add = args
            .iter()
            .any(|a| matches!(a, Arg::Flag(f) if is(f, &["add", "addObject"])));
        let names: Vec<String> = values(args)
            .filter_map(Value::text)
            .map(str::to_owned)
            .collect();
        let (children, parent) = if world {
            (&names[..], None)
        } else {
            match names.split_last() {
                Some((parent, children)) if !children.is_empty() => (children, Some(parent)),
                _ => {
                    self.skip(line, "parent", "needs a child and a parent");
                    return;
                }
            }
        };
        let parent_index = match parent {
            None => None,
            Some(p) => match self.resolve(p) {
                Some(i) => Some(i),
                None => {
                    self.skip(line, format!("parent … \"{p}\""), "parent not found");
                    return;
                }
            },
        };
        for child in children {
            let Some(c) = self.resolve(child) else {
                self.skip(line, format!("parent \"{child}\""), "node not found");
                continue;
            };
            if add {
                self.skip(
                    line,
                    format!("parent -add \"{child}\""),
                    "instancing: only the first parent is used",
                );
                continue;
            }
            if parent_index == Some(c) {
                continue;
            }
            if let Some(n) = self.scene.nodes.get_mut(c) {
                n.parent = parent_index;
            }
        }
    }
}

/// The values (not flags) of an argument list.
pub(super) fn values(args: &[Arg]) -> impl Iterator<Item = &Value> {
    args.iter().filter_map(|a| match a {
        Arg::Val(v) => Some(v),
        Arg::Flag(_) => None,
    })
}
