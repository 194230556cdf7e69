//! Python values as scene file values: keys by the scene file's names or Maya's, ramps as
//! `(position, value[, interp])` points.

use super::*;

/// `densityScale` → `density_scale`: Maya's attribute names to the scene file's keys.
pub(crate) fn snake(key: &str) -> String {
    let mut out = String::new();
    for c in key.chars() {
        if c.is_ascii_uppercase() {
            if !out.is_empty() {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// A Python value as a scene file value: bools, numbers, strings, lists, tuples, dicts (keys
/// in either naming), numpy scalars and arrays; a ramp's points may be tuples
/// `(position, value[, interp])`.
pub(crate) fn to_toml(value: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    if let Ok(b) = value.cast::<pyo3::types::PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if let Ok(i) = value.extract::<i64>() {
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(f) = value.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    if let Ok(s) = value.extract::<String>() {
        return Ok(toml::Value::String(s));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        return Ok(toml::Value::Table(to_table(d, what)?));
    }
    // numpy arrays become lists
    let value = if value.hasattr("tolist")? && !value.is_instance_of::<PyList>() {
        value.call_method0("tolist")?
    } else {
        value.clone()
    };
    if let Ok(items) = value.try_iter() {
        let items: Vec<Bound<'_, PyAny>> = items.collect::<PyResult<_>>()?;
        let is_point = |p: &Bound<'_, PyAny>| {
            p.is_instance_of::<PyTuple>()
                && p.len().is_ok_and(|n| (2..=3).contains(&n))
                && p.get_item(0).is_ok_and(|x| x.extract::<f64>().is_ok())
        };
        let points = !items.is_empty() && items.iter().all(is_point);
        let mut out = Vec::new();
        for item in &items {
            if points {
                let mut t = toml::Table::new();
                t.insert("position".into(), to_toml(&item.get_item(0)?, what)?);
                t.insert("value".into(), to_toml(&item.get_item(1)?, what)?);
                if item.len()? == 3 {
                    t.insert("interp".into(), to_toml(&item.get_item(2)?, what)?);
                }
                out.push(toml::Value::Table(t));
            } else {
                out.push(to_toml(item, what)?);
            }
        }
        return Ok(toml::Value::Array(out));
    }
    Err(PyTypeError::new_err(format!(
        "{what}: a {} is not a value a scene holds (numbers, strings, lists, dicts)",
        value.get_type().name()?
    )))
}

pub(crate) fn to_table(d: &Bound<'_, PyDict>, what: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key = snake(&k.extract::<String>()?);
        if v.is_none() {
            continue;
        }
        let value = to_toml(&v, &format!("{what}.{key}"))?;
        t.insert(key, value);
    }
    Ok(t)
}

/// A method's keyword arguments as a scene file table (none: empty).
pub(crate) fn keywords(attrs: Option<&Bound<'_, PyDict>>, what: &str) -> PyResult<toml::Table> {
    attrs.map_or_else(|| Ok(toml::Table::new()), |a| to_table(a, what))
}
