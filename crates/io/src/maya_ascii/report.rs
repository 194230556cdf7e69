//! What was read of each attribute and what was skipped, and the file's units.

use super::*;

/// What nimbus did with one attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Read and used.
    Read,
    /// Understood and deliberately not used (the reason says why).
    Ignored,
    /// Not understood: a bad value, a wrong count, an unknown form (the reason says what).
    NotParsed,
}

/// One attribute of one node and what nimbus did with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// Line of the `setAttr` (or the `connectAttr` driving it).
    pub line: usize,
    /// The node.
    pub node: String,
    /// The node's type.
    pub node_type: String,
    /// The attribute as written (`cl[0].clp`), the destination attribute of a connection, or
    /// one of two summary lines: `(contents)` (what feeds a fluid's grids) and `(transform)` (a
    /// node of another type parenting a shape, read as a transform).
    pub attribute: String,
    /// What happened.
    pub status: Status,
    /// Why, or a note (may be empty for a plain read).
    pub reason: String,
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let status = match self.status {
            Status::Read => "read",
            Status::Ignored => "ignored",
            Status::NotParsed => "NOT PARSED",
        };
        write!(
            f,
            "line {}: {}.{} ({}): {status}",
            self.line, self.node, self.attribute, self.node_type
        )?;
        if !self.reason.is_empty() {
            write!(f, ": {}", self.reason)?;
        }
        Ok(())
    }
}

/// A node, command or reference that nimbus skipped.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Skipped {
    /// Line of the statement.
    pub line: usize,
    /// What was skipped (`createNode imagePlane "imagePlane1"`, `unknownCommand`, ...).
    pub what: String,
    /// Why.
    pub reason: String,
}

impl fmt::Display for Skipped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "line {}: skipped {}: {}",
            self.line, self.what, self.reason
        )
    }
}

/// The file's units while parsing.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Units {
    /// Normalised linear unit.
    pub linear: String,
    /// Normalised angle unit.
    pub angle: String,
    /// Time unit as written.
    pub time: String,
}

impl Default for Units {
    fn default() -> Self {
        Self {
            linear: "cm".into(),
            angle: "deg".into(),
            time: String::new(),
        }
    }
}

impl Units {
    /// Centimetres per unit of a normalised linear unit.
    pub(super) fn centimetres(unit: &str) -> Option<f64> {
        Some(match unit {
            "mm" => 0.1,
            "cm" => 1.0,
            "m" => 100.0,
            "km" => 100_000.0,
            "in" => 2.54,
            "ft" => 30.48,
            "yd" => 91.44,
            "mi" => 160_934.4,
            _ => return None,
        })
    }

    /// Sets the linear unit from a `currentUnit -l` value; false if unknown.
    pub(crate) fn set_linear(&mut self, value: &str) -> bool {
        let unit = match value {
            "mm" | "millimeter" | "millimetre" => "mm",
            "cm" | "centimeter" | "centimetre" => "cm",
            "m" | "meter" | "metre" => "m",
            "km" | "kilometer" | "kilometre" => "km",
            "in" | "inch" => "in",
            "ft" | "foot" => "ft",
            "yd" | "yard" => "yd",
            "mi" | "mile" => "mi",
            _ => return false,
        };
        self.linear = unit.into();
        true
    }

    /// Sets the angle unit from a `currentUnit -a` value; false if unknown.
    pub(crate) fn set_angle(&mut self, value: &str) -> bool {
        let unit = match value {
            "deg" | "degree" => "deg",
            "rad" | "radian" => "rad",
            "min" | "minute" => "min",
            "sec" | "second" => "sec",
            _ => return false,
        };
        self.angle = unit.into();
        true
    }

    /// Radians per unit of the angle unit.
    pub(crate) fn radians_per_angle_unit(&self) -> f64 {
        let degree = std::f64::consts::PI / 180.0;
        match self.angle.as_str() {
            "rad" => 1.0,
            "min" => degree / 60.0,
            "sec" => degree / 3600.0,
            _ => degree,
        }
    }
}
