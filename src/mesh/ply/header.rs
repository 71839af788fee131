//! The PLY header: the format, and each element's name, count and properties, checked against
//! the size of the file before anything is allocated for the elements.

/// How the body is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Encoding {
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian,
}

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

/// Each type with the name the PLY spec gives it and its sized alias.
const NAMES: [(Scalar, &str, &str); 8] = [
    (Scalar::I8, "char", "int8"),
    (Scalar::U8, "uchar", "uint8"),
    (Scalar::I16, "short", "int16"),
    (Scalar::U16, "ushort", "uint16"),
    (Scalar::I32, "int", "int32"),
    (Scalar::U32, "uint", "uint32"),
    (Scalar::F32, "float", "float32"),
    (Scalar::F64, "double", "float64"),
];

impl Scalar {
    /// The type a spec name or a sized alias (`uint8`, `float32`, ...) names.
    fn parse(name: &str) -> Option<Scalar> {
        let named = NAMES
            .iter()
            .find(|&&(_, spec, sized)| name == spec || name == sized);
        named.map(|&(s, ..)| s)
    }

    /// The spec's name of the type.
    pub(super) fn name(self) -> &'static str {
        NAMES.iter().find(|n| n.0 == self).map_or("", |n| n.1)
    }

    pub(super) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    pub(super) fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Scalar(Scalar),
    /// A count of type `count`, then that many `item`s.
    List {
        count: Scalar,
        item: Scalar,
    },
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Property {
    pub name: String,
    pub kind: Kind,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Element {
    pub name: String,
    pub count: usize,
    pub properties: Vec<Property>,
    /// The header line that declares it.
    pub line: usize,
}

impl Element {
    /// The fewest bytes one element takes: binary, each scalar's size and each list's count
    /// (an empty list); ASCII, one character and a separator per number.
    pub(super) fn min_bytes(&self, encoding: Encoding) -> usize {
        self.properties
            .iter()
            .map(|p| match (encoding, p.kind) {
                (Encoding::Ascii, _) => 2,
                (_, Kind::Scalar(s)) => s.size(),
                (_, Kind::List { count, .. }) => count.size(),
            })
            .sum()
    }

    pub(super) fn property(&self, name: &str) -> Option<usize> {
        self.properties.iter().position(|p| p.name == name)
    }
}

#[derive(Debug)]
pub(super) struct Header {
    pub encoding: Encoding,
    pub elements: Vec<Element>,
    /// Where the body starts (after `end_header` and its line break).
    pub body: usize,
    /// Line breaks in the header: the body's first line is `lines + 1`.
    pub lines: usize,
}

/// A header error: the line (1-based) and the message.
pub(super) type HeaderError = (Option<usize>, String);

/// Headers are short (a few hundred bytes); past this the file is not a PLY header.
const MAX_HEADER_BYTES: usize = 1 << 20;

/// Reads and checks the header at the start of `bytes`.
pub(super) fn parse_header(bytes: &[u8]) -> Result<Header, HeaderError> {
    if !bytes.starts_with(b"ply") || !matches!(bytes.get(3), Some(b'\n' | b'\r')) {
        return Err((
            None,
            "is not a PLY file (it does not start with a line 'ply')".to_string(),
        ));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut at = 0;
    let mut line = 0;
    loop {
        if at > MAX_HEADER_BYTES {
            return Err((
                None,
                format!(
                    "the header runs past {MAX_HEADER_BYTES} bytes (1 MiB), gouraud's limit for a \
                     PLY header, without an end_header line"
                ),
            ));
        }
        if at >= bytes.len() {
            return Err((None, "the header has no end_header line".to_string()));
        }
        let end = bytes[at..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| at + i);
        line += 1;
        let text = String::from_utf8_lossy(&bytes[at..end]);
        at = end + 1;
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        if header_line(&words, line, &mut encoding, &mut elements).map_err(|m| (Some(line), m))? {
            break;
        }
    }
    let Some(encoding) = encoding else {
        return Err((None, "the header has no format line".to_string()));
    };
    let header = Header {
        encoding,
        elements,
        body: at.min(bytes.len()),
        lines: line,
    };
    check_counts(&header, bytes.len())?;
    Ok(header)
}

/// Reads one header line's words (`line` is its number) into the encoding or the elements;
/// true at `end_header`.
fn header_line(
    words: &[&str],
    line: usize,
    encoding: &mut Option<Encoding>,
    elements: &mut Vec<Element>,
) -> Result<bool, String> {
    let (name, kind) = match words {
        [] | ["comment", ..] | ["obj_info", ..] => return Ok(false),
        ["ply"] if line == 1 => return Ok(false),
        ["format", name, _version] => {
            *encoding = Some(match *name {
                "ascii" => Encoding::Ascii,
                "binary_little_endian" => Encoding::BinaryLittleEndian,
                "binary_big_endian" => Encoding::BinaryBigEndian,
                other => {
                    return Err(format!(
                        "format '{other}': expected ascii, binary_little_endian or \
                         binary_big_endian"
                    ));
                }
            });
            return Ok(false);
        }
        ["element", name, count] => {
            let Ok(count) = count.parse::<usize>() else {
                return Err(format!(
                    "element {name}: the count '{count}' is not a number of elements"
                ));
            };
            elements.push(Element {
                name: name.to_string(),
                count,
                properties: Vec::new(),
                line,
            });
            return Ok(false);
        }
        ["property", "list", count, item, name] => {
            let (Some(count), Some(item)) = (Scalar::parse(count), Scalar::parse(item)) else {
                return Err(format!(
                    "property list {count} {item} {name}: unknown type (char, uchar, short, \
                     ushort, int, uint, float, double or their sized names)"
                ));
            };
            if !count.is_integer() {
                return Err(format!(
                    "property list {name}: the count type must be an integer type"
                ));
            }
            (name, Kind::List { count, item })
        }
        ["property", kind, name] => {
            let Some(kind) = Scalar::parse(kind) else {
                return Err(format!(
                    "property {kind} {name}: unknown type (char, uchar, short, ushort, int, \
                     uint, float, double or their sized names)"
                ));
            };
            (name, Kind::Scalar(kind))
        }
        ["end_header"] => return Ok(true),
        [keyword, ..] => return Err(format!("'{keyword}' is not a PLY header line")),
    };
    let Some(element) = elements.last_mut() else {
        return Err(format!("property {name} comes before any element"));
    };
    element.properties.push(Property {
        name: name.to_string(),
        kind,
    });
    Ok(false)
}

/// Every element's count must fit the bytes after the header, so that a count is never
/// trusted for an allocation the file could not fill.
fn check_counts(header: &Header, file_bytes: usize) -> Result<(), HeaderError> {
    let body = file_bytes - header.body;
    let mut needed = 0usize;
    for e in &header.elements {
        let each = e.min_bytes(header.encoding);
        needed = needed.saturating_add(e.count.saturating_mul(each));
        if needed > body {
            return Err((
                Some(e.line),
                format!(
                    "element {} {}: the file is truncated or the count is wrong: the elements \
                     up to these need at least {needed} bytes after the header, which has \
                     {body}",
                    e.name, e.count
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_header_is_read_with_its_elements_and_types() {
        let text = b"ply\r\nformat binary_big_endian 1.0\ncomment made by hand\n\
            element vertex 2\nproperty float32 x\nproperty double y\nproperty uchar red\n\
            element face 1\nproperty list uint8 int vertex_indices\nend_header\n";
        let mut bytes = text.to_vec();
        bytes.extend([0u8; 2 * (4 + 8 + 1) + 1]);
        let h = parse_header(&bytes).unwrap();
        assert_eq!(h.encoding, Encoding::BinaryBigEndian);
        assert_eq!(h.body, text.len());
        assert_eq!(h.lines, 10);
        assert_eq!(h.elements[0].name, "vertex");
        assert_eq!(h.elements[0].count, 2);
        assert_eq!(h.elements[0].properties[1].kind, Kind::Scalar(Scalar::F64));
        assert_eq!(
            h.elements[1].properties[0].kind,
            Kind::List {
                count: Scalar::U8,
                item: Scalar::I32
            }
        );
        // One byte short of the fewest the elements take.
        let err = parse_header(&bytes[..bytes.len() - 1]).unwrap_err();
        assert_eq!(err.0, Some(8), "{err:?}");
        assert!(err.1.contains("truncated"), "{err:?}");
    }

    #[test]
    fn bad_headers_name_their_line() {
        let fails = |text: &str| parse_header(text.as_bytes()).unwrap_err();
        assert!(fails("plx\n").1.contains("not a PLY file"));
        assert_eq!(
            fails("ply\nformat ascii 1.0\nelement vertex x\n").0,
            Some(3)
        );
        assert_eq!(
            fails("ply\nformat ascii 1.0\nproperty float x\n").0,
            Some(3)
        );
        assert_eq!(
            fails("ply\nformat ascii 1.0\nelement v 1\nproperty float16 x\n").0,
            Some(4)
        );
        assert!(
            fails("ply\nformat ascii 1.0\nelement v 1\nproperty list float int i\n")
                .1
                .contains("integer")
        );
        assert!(fails("ply\nformat utf8 1.0\n").1.contains("format 'utf8'"));
        assert!(fails("ply\nformat ascii 1.0\n").1.contains("end_header"));
        assert!(fails("ply\nend_header\n").1.contains("no format"));
        let long = format!(
            "ply\nformat ascii 1.0\n{}",
            "comment padding\n".repeat(70_000)
        );
        assert!(
            fails(&long)
                .1
                .starts_with("the header runs past 1048576 bytes (1 MiB)"),
            "{:?}",
            fails(&long)
        );
        assert!(
            fails("ply\nformat ascii 1.0\nvertex 1 2 3\n")
                .1
                .contains("'vertex'")
        );
        // A count no file of this size could hold.
        let err = fails(
            "ply\nformat ascii 1.0\nelement vertex 18446744073709551615\nproperty float x\nend_header\n",
        );
        assert!(err.1.contains("truncated"), "{err:?}");
    }
}
