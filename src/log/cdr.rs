//! Hand-written CDR (little-endian, XCDR1 as ROS 2 uses it) for wvbi's flat float64 messages.
//!
//! A message is the 4-byte encapsulation header `00 01 00 00` followed by the fields; each
//! primitive is aligned to its size relative to the first byte after the header, a sequence is a
//! `u32` count followed by its elements, a fixed array has no count. The generic decoder for any
//! `ros2msg` schema (measured logs) is in [`super::ros2msg`].

use super::schema::MessageType;

/// The CDR encapsulation header: representation id CDR_LE, options 0.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Why a CDR message could not be decoded.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CdrError {
    /// The message is shorter than its fields need.
    #[error("CDR message ends at byte {len} but field `{field}` needs {need} more bytes")]
    Truncated {
        field: String,
        len: usize,
        need: usize,
    },
    /// The encapsulation header is not little-endian CDR.
    #[error(
        "CDR encapsulation header {found:02x?} is not little-endian CDR (00 01 00 00); big-endian CDR is not supported"
    )]
    Header { found: Vec<u8> },
    /// Arrays of one message disagree on the number of entries.
    #[error("field `{field}` has {found} entries, the message's first array has {expected}")]
    EntryCount {
        field: String,
        found: usize,
        expected: usize,
    },
    /// Bytes left over after the last field.
    #[error("{extra} bytes left after the last field of {schema}")]
    Trailing { schema: String, extra: usize },
}

/// Pads `out` with zeros so that the next write is aligned to `align` relative to the byte after
/// the encapsulation header.
fn pad(out: &mut Vec<u8>, start: usize, align: usize) {
    let pos = out.len() - start;
    let rem = pos % align;
    if rem != 0 {
        out.resize(out.len() + align - rem, 0);
    }
}

/// Appends one wvbi message to `out`: `values` laid out field by field (see [`super::schema`]).
/// The caller checks `values.len() == kind.width(entries)`.
pub fn encode(kind: MessageType, entries: usize, values: &[f64], out: &mut Vec<u8>) {
    debug_assert_eq!(values.len(), kind.width(entries));
    out.extend_from_slice(&CDR_LE_HEADER);
    let start = out.len();
    let mut at = 0;
    for field in kind.fields() {
        if field.per_entry {
            pad(out, start, 4);
            let n =
                u32::try_from(entries).expect("entry count fits in u32 (checked by the writer)");
            out.extend_from_slice(&n.to_le_bytes());
            if entries > 0 {
                pad(out, start, 8);
            }
            for v in &values[at..at + entries] {
                out.extend_from_slice(&v.to_le_bytes());
            }
            at += entries;
        } else {
            pad(out, start, 8);
            out.extend_from_slice(&values[at].to_le_bytes());
            at += 1;
        }
    }
}

/// The number of bytes [`encode`] writes for one message.
pub fn encoded_len(kind: MessageType, entries: usize) -> usize {
    let mut pos = 0usize;
    for field in kind.fields() {
        if field.per_entry {
            pos = pos.next_multiple_of(4) + 4;
            if entries > 0 {
                pos = pos.next_multiple_of(8) + 8 * entries;
            }
        } else {
            pos = pos.next_multiple_of(8) + 8;
        }
    }
    4 + pos
}

/// A little-endian CDR cursor over a message body (after the 4-byte header).
pub(crate) struct Cursor<'a> {
    body: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    /// Checks the header and returns a cursor at the first field.
    pub(crate) fn new(data: &'a [u8]) -> Result<Cursor<'a>, CdrError> {
        if data.len() < 4 {
            return Err(CdrError::Truncated {
                field: "<encapsulation header>".into(),
                len: data.len(),
                need: 4 - data.len(),
            });
        }
        // Representation id 0x0001 is CDR_LE; the options bytes are ignored (padding hints).
        if data[0] != 0x00 || data[1] != 0x01 {
            return Err(CdrError::Header {
                found: data[..4].to_vec(),
            });
        }
        Ok(Cursor {
            body: &data[4..],
            pos: 0,
        })
    }

    pub(crate) fn align(&mut self, align: usize) {
        self.pos = self.pos.next_multiple_of(align);
    }

    pub(crate) fn take(&mut self, n: usize, field: &str) -> Result<&'a [u8], CdrError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.body.len());
        match end {
            Some(end) => {
                let bytes = &self.body[self.pos..end];
                self.pos = end;
                Ok(bytes)
            }
            None => Err(CdrError::Truncated {
                field: field.to_string(),
                len: self.body.len() + 4,
                need: (self.pos + n).saturating_sub(self.body.len()),
            }),
        }
    }

    pub(crate) fn u32(&mut self, field: &str) -> Result<u32, CdrError> {
        self.align(4);
        let b = self.take(4, field)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    pub(crate) fn remaining(&self) -> usize {
        self.body.len().saturating_sub(self.pos)
    }
}

/// Decodes one wvbi message, appending its values (field by field) to `out`; returns the number
/// of labelled entries (0 for a type without arrays).
pub fn decode(kind: MessageType, data: &[u8], out: &mut Vec<f64>) -> Result<usize, CdrError> {
    let mut cur = Cursor::new(data)?;
    let mut entries: Option<usize> = None;
    for field in kind.fields() {
        if field.per_entry {
            let n = cur.u32(field.name)? as usize;
            if let Some(expected) = entries
                && expected != n
            {
                return Err(CdrError::EntryCount {
                    field: field.name.to_string(),
                    found: n,
                    expected,
                });
            }
            entries = Some(n);
            if n > 0 {
                cur.align(8);
                let bytes = cur.take(n.saturating_mul(8), field.name)?;
                out.extend(
                    bytes
                        .chunks_exact(8)
                        .map(|c| f64::from_le_bytes(c.try_into().expect("8-byte chunk"))),
                );
            }
        } else {
            cur.align(8);
            let b = cur.take(8, field.name)?;
            out.push(f64::from_le_bytes(b.try_into().expect("8 bytes")));
        }
    }
    // CDR allows up to 3 bytes of final padding (serialisers pad the body to 4 bytes).
    if cur.remaining() > 3 {
        return Err(CdrError::Trailing {
            schema: kind.schema_name().to_string(),
            extra: cur.remaining(),
        });
    }
    Ok(entries.unwrap_or(0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_of_vertical_lateral() {
        let mut out = Vec::new();
        encode(
            MessageType::VerticalLateral,
            2,
            &[1.0, 2.0, 3.0, 4.0],
            &mut out,
        );
        // header; then, relative to the byte after it: u32 count 2 at 0, pad to 8, 2 f64 at 8,
        // u32 count 2 at 24, pad to 32, 2 f64 at 32.
        assert_eq!(&out[..4], &CDR_LE_HEADER);
        assert_eq!(&out[4..8], &2u32.to_le_bytes());
        assert_eq!(&out[8..12], &[0, 0, 0, 0]);
        assert_eq!(&out[12..20], &1.0f64.to_le_bytes());
        assert_eq!(&out[28..32], &2u32.to_le_bytes());
        assert_eq!(&out[36..44], &3.0f64.to_le_bytes());
        assert_eq!(out.len(), 52);
        assert_eq!(out.len(), encoded_len(MessageType::VerticalLateral, 2));
        let mut back = Vec::new();
        assert_eq!(
            decode(MessageType::VerticalLateral, &out, &mut back).unwrap(),
            2
        );
        assert_eq!(back, vec![1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn every_type_round_trips_bit_exact() {
        for kind in MessageType::ALL {
            for entries in [0usize, 1, 3, 7] {
                if !kind.has_entries() && entries != 0 {
                    continue;
                }
                let values: Vec<f64> = (0..kind.width(entries))
                    .map(|i| f64::from_bits(0x3ff0_0000_0000_0001 + i as u64 * 0x1234_5678))
                    .collect();
                let mut out = Vec::new();
                encode(kind, entries, &values, &mut out);
                assert_eq!(out.len(), encoded_len(kind, entries), "{kind:?} {entries}");
                let mut back = Vec::new();
                decode(kind, &out, &mut back).unwrap();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&back), bits(&values), "{kind:?} {entries}");
            }
        }
    }

    #[test]
    fn short_and_foreign_messages_are_errors_not_panics() {
        let mut out = Vec::new();
        encode(MessageType::VerticalLateral, 3, &[0.0; 6], &mut out);
        for cut in 0..out.len() {
            let mut back = Vec::new();
            assert!(decode(MessageType::VerticalLateral, &out[..cut], &mut back).is_err());
        }
        let mut be = out.clone();
        be[1] = 0x00;
        assert!(matches!(
            decode(MessageType::VerticalLateral, &be, &mut Vec::new()),
            Err(CdrError::Header { .. })
        ));
        // A huge count must not allocate or panic.
        let mut huge = out.clone();
        huge[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(decode(MessageType::VerticalLateral, &huge, &mut Vec::new()).is_err());
    }
}
