//! The scene's current time and its animation curves evaluated at a time.

use super::*;

/// `time1.outTime` (`o`), 1 without one.
pub(super) fn current_time(raw: &RawScene) -> f64 {
    raw.nodes
        .iter()
        .filter(|n| n.kind == Kind::Time)
        .flat_map(|n| n.attrs.iter())
        .filter(|a| a.attr == "o" || a.attr == "outTime")
        .filter_map(|a| attr::scalar(a).ok())
        .next_back()
        .unwrap_or(1.0)
}

/// An animation curve's keys (time, value), sorted by time.
pub(super) fn curve_keys(node: &RawNode) -> Vec<(f64, f64)> {
    let mut keys: BTreeMap<u32, (Option<f64>, Option<f64>)> = BTreeMap::new();
    for set in &node.attrs {
        let Ok(path) = attr::parse_path(&set.attr) else {
            continue;
        };
        let [first, rest @ ..] = path.as_slice() else {
            continue;
        };
        if first.name != "ktv" && first.name != "keyTimeValue" {
            continue;
        }
        let Some((lo, hi)) = first.index.range() else {
            continue;
        };
        let Ok(numbers) = attr::numbers(set) else {
            continue;
        };
        match rest {
            [] => {
                if numbers.len() as u64 != 2 * (u64::from(hi - lo) + 1) {
                    continue;
                }
                for (k, pair) in (lo..=hi).zip(numbers.chunks_exact(2)) {
                    if let [t, v] = pair {
                        keys.insert(k, (Some(*t), Some(*v)));
                    }
                }
            }
            [child] if lo == hi => {
                let Some(&n) = numbers.first() else { continue };
                let e = keys.entry(lo).or_default();
                match child.name {
                    "kt" | "keyTime" => e.0 = Some(n),
                    "kv" | "keyValue" => e.1 = Some(n),
                    _ => {}
                }
            }
            _ => {}
        }
    }
    let mut out: Vec<(f64, f64)> = keys
        .into_values()
        .filter_map(|(t, v)| Some((t?, v?)))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// The curve's value at `time`: linear between keys, constant beyond the ends.
pub(super) fn evaluate_curve(node: &RawNode, time: f64) -> Option<f64> {
    let keys = curve_keys(node);
    let (first, last) = (keys.first()?, keys.last()?);
    if time <= first.0 {
        return Some(first.1);
    }
    if time >= last.0 {
        return Some(last.1);
    }
    keys.windows(2).find_map(|w| match w {
        [a, b] if time >= a.0 && time <= b.0 => {
            let span = b.0 - a.0;
            let t = if span > 0.0 { (time - a.0) / span } else { 0.0 };
            Some(a.1 + (b.1 - a.1) * t)
        }
        _ => None,
    })
}
