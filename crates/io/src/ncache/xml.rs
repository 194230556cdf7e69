//! The XML description file (`<Autodesk_Cache_File>`): reading and writing.

use std::fmt::Write as _;
use std::path::Path;

use super::error::{Error, Result};
use super::{CacheKind, ChannelInfo, ChannelType, Description, Format, Sampling};

/// Ticks per frame when the description does not say (24 fps).
const DEFAULT_TICKS_PER_FRAME: u32 = 250;

/// Reads the description at `xml`.
pub(crate) fn read(xml: &Path) -> Result<Description> {
    let bytes = std::fs::read(xml).map_err(|source| Error::Io {
        path: xml.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8(bytes).map_err(|e| Error::Xml {
        path: xml.to_path_buf(),
        message: format!("not UTF-8 text ({e})"),
    })?;
    parse(xml, &text)
}

fn bad(xml: &Path, message: impl Into<String>) -> Error {
    Error::Xml {
        path: xml.to_path_buf(),
        message: message.into(),
    }
}

/// Parses description text; `xml` is its path (for the data files and messages).
pub(crate) fn parse(xml: &Path, text: &str) -> Result<Description> {
    let doc = roxmltree::Document::parse(text).map_err(|e| bad(xml, e.to_string()))?;
    let root = doc.root_element();
    if root.tag_name().name() != "Autodesk_Cache_File" {
        return Err(bad(
            xml,
            format!(
                "the root element is <{}>, expected <Autodesk_Cache_File>",
                root.tag_name().name()
            ),
        ));
    }
    let element = |name: &str| root.children().find(|n| n.has_tag_name(name));
    let required = |name: &str, attribute: &str| -> Result<String> {
        let node = element(name).ok_or_else(|| bad(xml, format!("no <{name}> element")))?;
        node.attribute(attribute)
            .map(str::to_owned)
            .ok_or_else(|| bad(xml, format!("<{name}> has no {attribute} attribute")))
    };

    let kind = match required("cacheType", "Type")?.as_str() {
        "OneFile" => CacheKind::OneFile,
        "OneFilePerFrame" => CacheKind::OneFilePerFrame,
        other => {
            return Err(bad(
                xml,
                format!("<cacheType Type=\"{other}\">, expected OneFile or OneFilePerFrame"),
            ));
        }
    };
    let format = match required("cacheType", "Format")?.as_str() {
        "mcc" => Format::Mcc,
        "mcx" => Format::Mcx,
        other => {
            return Err(bad(
                xml,
                format!("<cacheType Format=\"{other}\">, expected mcc or mcx"),
            ));
        }
    };
    let range = required("time", "Range")?;
    let (start_tick, end_tick) = parse_range(&range).ok_or_else(|| {
        bad(
            xml,
            format!("<time Range=\"{range}\">, expected START-END ticks"),
        )
    })?;
    let ticks_per_frame = match element("cacheTimePerFrame") {
        None => DEFAULT_TICKS_PER_FRAME,
        Some(node) => {
            let value = node
                .attribute("TimePerFrame")
                .ok_or_else(|| bad(xml, "<cacheTimePerFrame> has no TimePerFrame attribute"))?;
            match value.trim().parse::<u32>() {
                Ok(t) if t > 0 => t,
                _ => {
                    return Err(bad(
                        xml,
                        format!(
                            "<cacheTimePerFrame TimePerFrame=\"{value}\">, expected a positive \
                             number of ticks"
                        ),
                    ));
                }
            }
        }
    };
    let extra = root
        .children()
        .filter(|n| n.has_tag_name("extra"))
        .map(|n| n.text().unwrap_or("").trim().to_owned())
        .collect();

    let mut channels = Vec::new();
    if let Some(list) = element("Channels") {
        for node in list.children().filter(roxmltree::Node::is_element) {
            channels.push(channel(xml, node, start_tick, end_tick, ticks_per_frame)?);
        }
    }
    Ok(Description {
        path: xml.to_path_buf(),
        kind,
        format,
        ticks_per_frame,
        start_tick,
        end_tick,
        channels,
        extra,
    })
}

fn channel(
    xml: &Path,
    node: roxmltree::Node<'_, '_>,
    start_tick: i64,
    end_tick: i64,
    ticks_per_frame: u32,
) -> Result<ChannelInfo> {
    let element = node.tag_name().name();
    let name = node
        .attribute("ChannelName")
        .ok_or_else(|| bad(xml, format!("<{element}> has no ChannelName attribute")))?
        .to_owned();
    let type_name = node.attribute("ChannelType").ok_or_else(|| {
        bad(
            xml,
            format!("channel `{name}` has no ChannelType attribute"),
        )
    })?;
    let kind = ChannelType::from_name(type_name).ok_or_else(|| Error::UnknownChannelType {
        path: xml.to_path_buf(),
        channel: name.clone(),
        found: type_name.to_owned(),
    })?;
    let sampling = match node.attribute("SamplingType").unwrap_or("Regular") {
        "Regular" => Sampling::Regular,
        "Irregular" => Sampling::Irregular,
        other => {
            return Err(bad(
                xml,
                format!(
                    "channel `{name}` has SamplingType `{other}`, expected Regular or Irregular"
                ),
            ));
        }
    };
    let number = |attribute: &str, default: i64| -> Result<i64> {
        match node.attribute(attribute) {
            None => Ok(default),
            Some(v) => v.trim().parse::<i64>().map_err(|_| {
                bad(
                    xml,
                    format!("channel `{name}` has {attribute}=\"{v}\", expected an integer"),
                )
            }),
        }
    };
    let sampling_rate = u32::try_from(number("SamplingRate", i64::from(ticks_per_frame))?)
        .map_err(|_| bad(xml, format!("channel `{name}` has a negative SamplingRate")))?;
    Ok(ChannelInfo {
        interpretation: node
            .attribute("ChannelInterpretation")
            .unwrap_or("")
            .to_owned(),
        kind,
        sampling,
        sampling_rate,
        start_tick: number("StartTime", start_tick)?,
        end_tick: number("EndTime", end_tick)?,
        name,
    })
}

/// `"250-7500"` (also `"-500--250"`) as (start, end).
fn parse_range(range: &str) -> Option<(i64, i64)> {
    let range = range.trim();
    // The separator is the first '-' after the first character.
    let split = range.char_indices().skip(1).find(|&(_, c)| c == '-')?.0;
    let (a, b) = (range.get(..split)?, range.get(split + 1..)?);
    Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
}

fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

/// The text of a description, laid out as Maya writes it.
pub(crate) fn render(d: &Description) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<Autodesk_Cache_File>\n");
    // `write!` to a String cannot fail.
    let _ = writeln!(
        s,
        "  <cacheType Type=\"{}\" Format=\"{}\"/>",
        match d.kind {
            CacheKind::OneFile => "OneFile",
            CacheKind::OneFilePerFrame => "OneFilePerFrame",
        },
        match d.format {
            Format::Mcc => "mcc",
            Format::Mcx => "mcx",
        }
    );
    let _ = writeln!(s, "  <time Range=\"{}-{}\"/>", d.start_tick, d.end_tick);
    let _ = writeln!(
        s,
        "  <cacheTimePerFrame TimePerFrame=\"{}\"/>",
        d.ticks_per_frame
    );
    s.push_str("  <cacheVersion Version=\"2.0\"/>\n");
    for e in &d.extra {
        let _ = writeln!(s, "  <extra>{}</extra>", escape(e));
    }
    s.push_str("  <Channels>\n");
    for (i, c) in d.channels.iter().enumerate() {
        let _ = writeln!(
            s,
            "    <channel{i} ChannelName=\"{}\" ChannelType=\"{}\" ChannelInterpretation=\"{}\" \
             SamplingType=\"{}\" SamplingRate=\"{}\" StartTime=\"{}\" EndTime=\"{}\"/>",
            escape(&c.name),
            c.kind.name(),
            escape(&c.interpretation),
            match c.sampling {
                Sampling::Regular => "Regular",
                Sampling::Irregular => "Irregular",
            },
            c.sampling_rate,
            c.start_tick,
            c.end_tick
        );
    }
    s.push_str("  </Channels>\n</Autodesk_Cache_File>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_with_negative_ticks() {
        assert_eq!(parse_range("250-7500"), Some((250, 7500)));
        assert_eq!(parse_range("-500--250"), Some((-500, -250)));
        assert_eq!(parse_range("-500-250"), Some((-500, 250)));
        assert_eq!(parse_range("250"), None);
        assert_eq!(parse_range("a-b"), None);
    }
}
