//! The command layer: statements become a raw node graph (nodes with their `setAttr` records,
//! parents, custom attributes), connections, units and file information. Nothing here knows what
//! an attribute means; `extract` does.

use super::lexer::{Lexer, Statement, SyntaxError, Tok, Token};
use super::{Skipped, Units};
use std::collections::HashMap;

mod graph;
mod kinds;
mod parser;

pub(crate) use graph::*;
use kinds::*;
use parser::*;

/// Parses a whole file's text into a [`RawScene`]; the only errors are syntax errors.
pub(crate) fn parse_commands(text: &str) -> Result<RawScene, SyntaxError> {
    let mut lexer = Lexer::new(text);
    let mut parser = Parser {
        scene: RawScene::default(),
        current: None,
    };
    while let Some(statement) = lexer.next_statement()? {
        parser.statement(statement);
    }
    Ok(parser.scene)
}

/// The short name of a node name or DAG path, leading `:` dropped.
pub(crate) fn short_name(name: &str) -> &str {
    let last = name.rsplit('|').next().unwrap_or(name);
    last.trim_start_matches(':')
}

/// Splits `node.attr` at the first `.`; `None` without a `.`.
pub(crate) fn split_plug(plug: &str) -> Option<(&str, &str)> {
    plug.split_once('.')
}

/// The node a name or DAG path refers to (see [`Parser::resolve`]).
pub(crate) fn resolve(scene: &RawScene, name: &str) -> Option<usize> {
    let parts: Vec<&str> = name
        .split('|')
        .filter(|p| !p.is_empty())
        .map(|p| p.trim_start_matches(':'))
        .collect();
    let (short, ancestors) = parts.split_last()?;
    let candidates = scene.by_name.get(*short)?;
    candidates
        .iter()
        .rev()
        .copied()
        .find(|&c| {
            // walk up the parents, matching the path from its end
            let mut node = scene.nodes.get(c).and_then(|n| n.parent);
            for want in ancestors.iter().rev() {
                match node.and_then(|p| scene.nodes.get(p)) {
                    Some(p) if short_name(&p.name) == *want => node = p.parent,
                    _ => return false,
                }
            }
            // an absolute path (leading `|`) must end at the world
            !(name.starts_with('|') && node.is_some())
        })
        .or_else(|| candidates.last().copied())
}
