//! The file's structure: the header, the index of its groups, and the channels of one group.

use super::*;

/// The `CACH` header group.
#[derive(Clone, Debug)]
pub(crate) struct Header {
    pub version: String,
    pub start_tick: i64,
    pub end_tick: i64,
}

/// One `MYCH` group: where its body lies and its time.
#[derive(Clone, Debug)]
pub(crate) struct GroupEntry {
    pub body_offset: u64,
    pub body_len: u64,
    pub tick: i64,
}

/// A data file's layout, read without reading the channel data.
#[derive(Clone, Debug)]
pub(crate) struct Index {
    pub format: Format,
    pub header: Header,
    pub groups: Vec<GroupEntry>,
}

/// Reads a group header at `pos`: checks its tag and type, and that its body fits the file.
/// Returns the body's offset and length.
pub(super) fn group_header(
    src: &mut dyn Source,
    path: &Path,
    pos: u64,
    format: Format,
    group_type: &[u8; 4],
) -> Result<(u64, u64)> {
    let what = format!("{} group header", tag_text(group_type));
    let header_len = format.chunk_header_len() + 4;
    let len = src.len();
    let bytes = src.read(path, pos, header_len, &what)?;
    let mut c = Cursor::new(&bytes, pos, path);
    let h = chunk_header(&mut c, format, &what)?;
    let group_tag = format.group_tag();
    expect_tag(
        &c,
        &h,
        &group_tag,
        &format!(
            "{} (a {} group, as the file starts with {})",
            tag_text(&group_tag),
            tag_text(group_type),
            tag_text(&group_tag)
        ),
    )?;
    if h.size < 4 {
        return Err(c.corrupt(format!(
            "{} group at offset {pos} has size {}, less than the 4 bytes of its type",
            tag_text(group_type),
            h.size
        )));
    }
    let type_offset = c.offset();
    let found = c.tag(&what)?;
    if &found != group_type {
        return Err(Error::WrongTag {
            path: path.to_path_buf(),
            offset: type_offset,
            found: tag_text(&found),
            expected: format!("group type {}", tag_text(group_type)),
        });
    }
    let body_offset = pos + header_len;
    let body_len = h.size - 4;
    check_range(
        path,
        len,
        body_offset,
        body_len,
        &format!("{} group body", tag_text(group_type)),
    )?;
    Ok((body_offset, body_len))
}

pub(super) fn parse_header(mut c: Cursor<'_>, format: Format) -> Result<Header> {
    let (mut version, mut start, mut end) = (String::new(), None, None);
    while c.remaining() > 0 {
        let h = chunk_header(&mut c, format, "CACH header chunk")?;
        let what = format!("{} chunk", tag_text(&h.tag));
        let data = chunk_data(&mut c, format, &h, &what)?;
        match &h.tag {
            b"VRSN" => version = nul_terminated(data),
            b"STIM" => start = Some(int_value(data, "STIM", &c)?),
            b"ETIM" => end = Some(int_value(data, "ETIM", &c)?),
            _ => {}
        }
    }
    match (start, end) {
        (Some(start_tick), Some(end_tick)) => Ok(Header {
            version,
            start_tick,
            end_tick,
        }),
        _ => Err(c.corrupt("the CACH header lacks its STIM or ETIM chunk".to_owned())),
    }
}

pub(super) fn nul_terminated(data: &[u8]) -> String {
    let end = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    String::from_utf8_lossy(data.get(..end).unwrap_or(data)).into_owned()
}

/// The format, from the first four bytes.
pub(super) fn detect(src: &mut dyn Source, path: &Path) -> Result<Format> {
    let bytes = src.read(path, 0, 4, "group tag FOR4 or FOR8")?;
    match bytes.as_ref() {
        b"FOR4" => Ok(Format::Mcc),
        b"FOR8" => Ok(Format::Mcx),
        other => Err(Error::WrongTag {
            path: path.to_path_buf(),
            offset: 0,
            found: tag_text(other),
            expected: "FOR4 or FOR8 (an nCache data file)".to_owned(),
        }),
    }
}

/// The `TIME` at the start of a `MYCH` body, if there is one.
pub(super) fn group_time(
    src: &mut dyn Source,
    path: &Path,
    format: Format,
    body_offset: u64,
    body_len: u64,
) -> Result<Option<i64>> {
    let header_len = format.chunk_header_len();
    if body_len < header_len {
        return Ok(None);
    }
    let bytes = src.read(path, body_offset, header_len, "MYCH first chunk header")?;
    let mut c = Cursor::new(&bytes, body_offset, path);
    let h = chunk_header(&mut c, format, "MYCH first chunk")?;
    if &h.tag != b"TIME" {
        return Ok(None);
    }
    if h.size > 8 {
        return Err(c.corrupt(format!(
            "TIME chunk at offset {} holds {} bytes, expected a 4-byte integer",
            h.offset, h.size
        )));
    }
    if h.size > body_len - header_len {
        return Err(Error::Truncated {
            path: path.to_path_buf(),
            what: "TIME chunk data (in its MYCH group)".to_owned(),
            needed: h.size,
            offset: body_offset + header_len,
            left: body_len - header_len,
        });
    }
    let data = src.read(path, body_offset + header_len, h.size, "TIME chunk data")?;
    let c = Cursor::new(&data, body_offset + header_len, path);
    int_value(&data, "TIME", &c).map(Some)
}

/// Reads the header and the place and time of every `MYCH` group, not their channels.
pub(crate) fn index(src: &mut dyn Source, path: &Path) -> Result<Index> {
    let format = detect(src, path)?;
    let (cach_offset, cach_len) = group_header(src, path, 0, format, b"CACH")?;
    let header = {
        let body = src.read(path, cach_offset, cach_len, "CACH group body")?;
        parse_header(Cursor::new(&body, cach_offset, path), format)?
    };
    let len = src.len();
    let mut pos = cach_offset + cach_len;
    let mut groups = Vec::new();
    let mut untimed = None;
    while pos < len {
        let (body_offset, body_len) = group_header(src, path, pos, format, b"MYCH")?;
        let time = group_time(src, path, format, body_offset, body_len)?;
        if time.is_none() && untimed.is_none() {
            untimed = Some(pos);
        }
        groups.push(GroupEntry {
            body_offset,
            body_len,
            tick: time.unwrap_or(header.start_tick),
        });
        pos = body_offset + body_len;
    }
    if let Some(at) = untimed.filter(|_| groups.len() > 1) {
        return Err(Error::Corrupt {
            path: path.to_path_buf(),
            message: format!(
                "the MYCH group at offset {at} has no TIME chunk, but the file holds {} time \
                 samples",
                groups.len()
            ),
        });
    }
    Ok(Index {
        format,
        header,
        groups,
    })
}

/// Reads the channels of one `MYCH` group.
pub(crate) fn read_group(
    src: &mut dyn Source,
    path: &Path,
    format: Format,
    entry: &GroupEntry,
) -> Result<Frame> {
    let body = src.read(path, entry.body_offset, entry.body_len, "MYCH group body")?;
    let channels = parse_channels(Cursor::new(&body, entry.body_offset, path), format)?;
    Ok(Frame {
        tick: entry.tick,
        channels,
    })
}

pub(super) fn parse_channels(mut c: Cursor<'_>, format: Format) -> Result<Vec<Channel>> {
    if c.peek_tag() == Some(*b"TIME") {
        let h = chunk_header(&mut c, format, "TIME chunk")?;
        chunk_data(&mut c, format, &h, "TIME chunk data")?;
    }
    let mut channels = Vec::new();
    while c.remaining() > 0 {
        let h = chunk_header(&mut c, format, "channel name chunk")?;
        expect_tag(&c, &h, b"CHNM", "CHNM (a channel name)")?;
        let name = nul_terminated(chunk_data(&mut c, format, &h, "channel name")?);

        let what = format!("SIZE chunk of channel `{name}`");
        let h = chunk_header(&mut c, format, &what)?;
        expect_tag(
            &c,
            &h,
            b"SIZE",
            &format!("SIZE (the element count of channel `{name}`)"),
        )?;
        let size = chunk_data(&mut c, format, &h, &what)?;
        let count = match size.len() {
            4 | 8 => be_uint(size),
            n => {
                return Err(c.corrupt(format!("{what} holds {n} bytes, expected a 4-byte count")));
            }
        };

        let what = format!("data chunk of channel `{name}`");
        let h = chunk_header(&mut c, format, &what)?;
        let element: u64 = match &h.tag {
            b"FBCA" => 4,
            b"FVCA" => 12,
            b"DBLA" => 8,
            b"DVCA" => 24,
            _ => {
                return Err(Error::WrongTag {
                    path: c.path.to_path_buf(),
                    offset: h.offset,
                    found: tag_text(&h.tag),
                    expected: format!("FBCA, FVCA, DBLA or DVCA (the data of channel `{name}`)"),
                });
            }
        };
        let expected = u128::from(count) * u128::from(element);
        if expected != u128::from(h.size) {
            return Err(Error::SizeMismatch {
                path: c.path.to_path_buf(),
                channel: name,
                tag: tag_text(&h.tag),
                count,
                expected,
                bytes: h.size,
            });
        }
        let what = format!("{} data of channel `{name}`", tag_text(&h.tag));
        let bytes = chunk_data(&mut c, format, &h, &what)?;
        let data = match &h.tag {
            b"FBCA" => ChannelData::Float(f32s(bytes)),
            b"FVCA" => ChannelData::Vector(triples(f32s(bytes))),
            b"DBLA" => ChannelData::Double(f64s(bytes)),
            _ => ChannelData::DoubleVector(triples(f64s(bytes))),
        };
        channels.push(Channel { name, data });
    }
    Ok(channels)
}

pub(super) fn f32s(bytes: &[u8]) -> Vec<f32> {
    bytes
        .as_chunks::<4>()
        .0
        .iter()
        .map(|b| f32::from_be_bytes(*b))
        .collect()
}

pub(super) fn f64s(bytes: &[u8]) -> Vec<f64> {
    bytes
        .as_chunks::<8>()
        .0
        .iter()
        .map(|b| f64::from_be_bytes(*b))
        .collect()
}

pub(super) fn triples<T: Copy>(flat: Vec<T>) -> Vec<[T; 3]> {
    flat.as_chunks::<3>().0.to_vec()
}

/// Parses a whole data file held in memory.
pub(crate) fn parse(path: &Path, bytes: &[u8]) -> Result<DataFile> {
    let mut src = SliceSource(bytes);
    let index = index(&mut src, path)?;
    let frames = index
        .groups
        .iter()
        .map(|g| read_group(&mut src, path, index.format, g))
        .collect::<Result<Vec<_>>>()?;
    Ok(DataFile {
        format: index.format,
        version: index.header.version,
        start_tick: index.header.start_tick,
        end_tick: index.header.end_tick,
        frames,
    })
}

// ---------------------------------------------------------------------------------------------
// Writing.

/// Builds the bytes of a data file.
pub(crate) struct Encoder {
    format: Format,
    buf: Vec<u8>,
}

impl Encoder {
    pub(crate) fn new(format: Format) -> Self {
        Self {
            format,
            buf: Vec::new(),
        }
    }

    pub(super) fn size_field(&mut self, size: u64) -> Result<(), String> {
        match self.format {
            Format::Mcc => {
                let size = u32::try_from(size).map_err(|_| {
                    format!(
                        "a chunk of {size} bytes is too large for the mcc format (FOR4 sizes are \
                         32-bit); write mcx"
                    )
                })?;
                self.buf.extend_from_slice(&size.to_be_bytes());
            }
            Format::Mcx => {
                self.buf.extend_from_slice(&[0; 4]);
                self.buf.extend_from_slice(&size.to_be_bytes());
            }
        }
        Ok(())
    }

    pub(super) fn pad(&mut self, size: u64) {
        let pad = self.format.padding(size) as usize;
        self.buf.resize(self.buf.len() + pad, 0);
    }

    /// A chunk holding `data`.
    pub(crate) fn chunk(&mut self, tag: &[u8; 4], data: &[u8]) -> Result<(), String> {
        self.buf.extend_from_slice(tag);
        self.size_field(data.len() as u64)?;
        self.buf.extend_from_slice(data);
        self.pad(data.len() as u64);
        Ok(())
    }

    /// An `FBCA` chunk of big-endian f32.
    pub(crate) fn floats(&mut self, values: &[f32]) -> Result<(), String> {
        let size = values.len() as u64 * 4;
        self.buf.extend_from_slice(b"FBCA");
        self.size_field(size)?;
        self.buf.reserve(values.len() * 4);
        for v in values {
            self.buf.extend_from_slice(&v.to_be_bytes());
        }
        self.pad(size);
        Ok(())
    }

    /// Starts a group of `group_type`; returns what [`Encoder::end_group`] needs.
    pub(crate) fn begin_group(&mut self, group_type: &[u8; 4]) -> usize {
        let start = self.buf.len();
        self.buf.extend_from_slice(&self.format.group_tag());
        match self.format {
            Format::Mcc => self.buf.extend_from_slice(&[0; 4]),
            Format::Mcx => self.buf.extend_from_slice(&[0; 12]),
        }
        self.buf.extend_from_slice(group_type);
        start
    }

    /// Fills in the size of the group begun at `start`.
    pub(crate) fn end_group(&mut self, start: usize) -> Result<(), String> {
        let header = self.format.chunk_header_len() as usize;
        let size = (self.buf.len() - start - header) as u64;
        let field = match self.format {
            Format::Mcc => u32::try_from(size)
                .map_err(|_| {
                    format!(
                        "a group of {size} bytes is too large for the mcc format (FOR4 sizes \
                         are 32-bit); write mcx"
                    )
                })?
                .to_be_bytes()
                .to_vec(),
            Format::Mcx => size.to_be_bytes().to_vec(),
        };
        let at = start + header - field.len();
        if let Some(slot) = self.buf.get_mut(at..at + field.len()) {
            slot.copy_from_slice(&field);
        }
        Ok(())
    }

    /// The bytes so far, leaving the encoder empty.
    pub(crate) fn take(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.buf)
    }
}
