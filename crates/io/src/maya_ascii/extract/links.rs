//! Maya's light linking: which lights light which fluids and meshes, from the lightLinker
//! nodes' `link` (`lnk[i].llnk` ← a light or light set, `lnk[i].olnk` ← an object, its
//! transform, or a set or shading group holding it) and `ignore` (`ign[i].lli`, `ign[i].oli`)
//! entries, written as `connectAttr` or `relationship` (commands/parser.rs turns those into the
//! same connections). A light lights an object where some link names both and no ignore does.
//! Lights in `defaultLightSet` light everything because Maya links that set to every shading
//! group; a file with no link entries at all lights everything.

use super::MayaMesh;
use crate::maya_ascii::{Connection, MayaFluid, MayaLight};
use std::collections::HashMap;

/// Fills each light's `unlinked` with the fluids and meshes it does not light, from the
/// entries of the `linkers` (the lightLinker nodes).
pub(super) fn link_lights(
    connections: &[Connection],
    linkers: &[&str],
    lights: &mut [MayaLight],
    fluids: &[MayaFluid],
    meshes: &[MayaMesh],
) {
    let mut entries: HashMap<EntryKey, Ends> = HashMap::new();
    // set → its members
    let mut members: HashMap<String, Vec<String>> = HashMap::new();
    for c in connections {
        let attr = c.destination_attr.as_str();
        if attr == "dsm" || attr.starts_with("dsm[") || attr.starts_with("dagSetMembers") {
            members
                .entry(c.destination.clone())
                .or_default()
                .push(c.source.clone());
            continue;
        }
        let Some((array, index, leaf)) = entry(attr) else {
            continue;
        };
        if !linkers.contains(&c.destination.as_str()) {
            continue;
        }
        let (ignore, light_end) = match (array, leaf) {
            ("lnk" | "link", "llnk" | "light") => (false, true),
            ("lnk" | "link", "olnk" | "object") => (false, false),
            ("ign" | "ignore", "lli" | "lightIgnored") => (true, true),
            ("ign" | "ignore", "oli" | "objectIgnored") => (true, false),
            _ => continue,
        };
        let slot = entries
            .entry((c.destination.clone(), index, ignore))
            .or_default();
        if light_end {
            slot.0 = Some(c.source.clone());
        } else {
            slot.1 = Some(c.source.clone());
        }
    }
    let pairs = |ignore: bool| -> Vec<(String, String)> {
        entries
            .iter()
            .filter(|(k, _)| k.2 == ignore)
            .filter_map(|(_, (l, o))| Some((l.clone()?, o.clone()?)))
            .collect()
    };
    let (links, ignores) = (pairs(false), pairs(true));
    if links.is_empty() {
        return;
    }
    // whether link end `end` names the node (shape, transform): itself, or a set holding it
    let names = |end: &str, shape: &str, transform: &str| {
        let mut open = vec![(end.to_owned(), 0)];
        while let Some((n, depth)) = open.pop() {
            if n == shape || (!transform.is_empty() && n == transform) {
                return true;
            }
            if depth < 4
                && let Some(m) = members.get(&n)
            {
                open.extend(m.iter().map(|x| (x.clone(), depth + 1)));
            }
        }
        false
    };
    let objects: Vec<(&str, &str)> = fluids
        .iter()
        .map(|f| (f.name.as_str(), f.transform.as_str()))
        .chain(
            meshes
                .iter()
                .map(|m| (m.name.as_str(), m.transform.as_str())),
        )
        .collect();
    for light in lights.iter_mut() {
        let (ls, lt) = (light.name.clone(), light.transform.clone());
        let pair = |list: &[(String, String)], os: &str, ot: &str| {
            list.iter()
                .any(|(l, o)| names(l, &ls, &lt) && names(o, os, ot))
        };
        light.unlinked = objects
            .iter()
            .filter(|(os, ot)| !pair(&links, os, ot) || pair(&ignores, os, ot))
            .map(|(os, _)| (*os).to_owned())
            .collect();
    }
}

/// A linker entry: the linker, the index, whether it is an ignore.
type EntryKey = (String, usize, bool);

/// What an entry names: its light end and its object end.
type Ends = (Option<String>, Option<String>);

/// `lnk[3].llnk` → ("lnk", 3, "llnk").
fn entry(attr: &str) -> Option<(&str, usize, &str)> {
    let (array, rest) = attr.split_once('[')?;
    let (index, rest) = rest.split_once(']')?;
    let leaf = rest.strip_prefix('.')?;
    Some((array, index.parse().ok()?, leaf))
}
