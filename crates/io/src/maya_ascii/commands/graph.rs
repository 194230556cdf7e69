//! The raw node graph the commands build: nodes with their `setAttr` records, connections, values.

use super::*;

/// A value of a `setAttr` (or any command argument).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Value {
    /// A number.
    Num(f64),
    /// A bare word (`yes`, `off`, an unquoted name, ...).
    Word(String),
    /// A string (quoted, or a parenthesised `"a" + "b"` concatenation).
    Str(String),
    /// Something else: a brace list, an expression; kept as text for messages.
    Other(String),
}

impl Value {
    /// The value as a number: numbers, and the boolean words as 1/0.
    pub(crate) fn number(&self) -> Option<f64> {
        match self {
            Value::Num(v) => Some(*v),
            Value::Word(w) => match w.as_str() {
                "yes" | "on" | "true" => Some(1.0),
                "no" | "off" | "false" => Some(0.0),
                _ => None,
            },
            _ => None,
        }
    }

    /// The value as text: strings and words.
    pub(crate) fn text(&self) -> Option<&str> {
        match self {
            Value::Str(s) | Value::Word(s) => Some(s),
            _ => None,
        }
    }

    /// A short form for messages.
    pub(crate) fn describe(&self) -> String {
        match self {
            Value::Num(v) => v.to_string(),
            Value::Word(w) => w.clone(),
            Value::Str(s) => format!("{s:?}"),
            Value::Other(s) => s.clone(),
        }
    }
}

/// A command argument: a flag (without its `-`) or a value.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Arg {
    /// `-name`.
    Flag(String),
    /// A value.
    Val(Value),
}

/// One `setAttr` on a node (or a value from an evaluated connection).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SetAttr {
    /// Line of the statement.
    pub line: usize,
    /// The attribute as written after the node name, without the leading `.` (`cl[0].clp`).
    pub attr: String,
    /// `-type`, if given.
    pub ty: Option<String>,
    /// The values after the attribute.
    pub values: Vec<Value>,
    /// Radians per unit of the angle unit in force at this statement.
    pub radians_per_angle_unit: f64,
    /// Where the value came from, when not a `setAttr` (an animation curve, for the report).
    pub origin: Option<String>,
}

/// The broad kinds of node nimbus reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// `transform` (and `joint`, read as one).
    Transform,
    /// `fluidShape`.
    Fluid,
    /// `camera`.
    Camera,
    /// A light shape.
    Light(nimbus_scene::light::LightKind),
    /// `cacheFile`.
    CacheFile,
    /// `cacheBlend`.
    CacheBlend,
    /// A time-driven animation curve (`animCurveTL`, `TA`, `TU`, `TT`).
    AnimCurve,
    /// `time` (`:time1`).
    Time,
    /// `mesh`: a polygon mesh shape.
    Mesh,
    /// A surface material (`lambert`, `blinn`, `phong`, `phongE`, `surfaceShader`).
    Material,
    /// Anything else (its transform attributes are kept in case it parents a shape).
    Other,
}

/// A node of the file.
#[derive(Clone, Debug)]
pub(crate) struct RawNode {
    /// Its name as written (namespaces kept, a leading `:` dropped).
    pub name: String,
    /// Its type as written (empty for default nodes only selected, never created).
    pub type_name: String,
    /// The kind nimbus reads it as.
    pub kind: Kind,
    /// Its DAG parent.
    pub parent: Option<usize>,
    /// Line of its `createNode` (or first mention).
    pub line: usize,
    /// Its attribute values, in file order.
    pub attrs: Vec<SetAttr>,
    /// Custom attribute names from `addAttr` (short and long).
    pub custom: Vec<String>,
}

/// A `connectAttr`, as written.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RawConnection {
    /// Line of the statement.
    pub line: usize,
    /// Source plug `node.attr`.
    pub source: String,
    /// Destination plug `node.attr`.
    pub destination: String,
}

/// Everything the command layer keeps.
#[derive(Debug, Default)]
pub(crate) struct RawScene {
    /// Nodes in creation order.
    pub nodes: Vec<RawNode>,
    /// Short name → node indices.
    pub by_name: HashMap<String, Vec<usize>>,
    /// Connections.
    pub connections: Vec<RawConnection>,
    /// Units from `currentUnit`.
    pub units: Units,
    /// `requires maya "…"`.
    pub maya_version: Option<String>,
    /// `requires` of plug-ins: (plug-in, version).
    pub plugins: Vec<(String, String)>,
    /// `fileInfo` pairs.
    pub file_info: Vec<(String, String)>,
    /// Skipped commands and nodes.
    pub skipped: Vec<Skipped>,
}
