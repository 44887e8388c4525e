//! The walk of a MATLAB Level 5 MAT-file: its header, each variable's element (compressed ones
//! inflated), each variable's class, shape and name ([`Contents`], [`scan`]), and the numbers of
//! one variable ([`decode`], through the `matfile` crate), every problem a message naming the
//! byte where it is and the variable.

use std::io::Read;

/// Largest total size of a MAT-file's variables once inflated [bytes]: 2 GiB.
const MAX_INFLATED_BYTES: u64 = 2 << 30;

/// A shape as MATLAB shows it: `3×1000`.
pub(super) fn shape(dims: &[usize]) -> String {
    dims.iter().map(usize::to_string).collect::<Vec<_>>().join("×")
}

/// What a MAT-file class that holds no numbers is; `None` for the numeric classes.
pub(super) fn non_numeric(class: u8) -> Option<&'static str> {
    match class {
        6..=15 => None,
        1 => Some("a cell array"),
        2 => Some("a struct"),
        3 => Some("an object"),
        4 => Some("a char array (text)"),
        5 => Some("a sparse matrix"),
        16 => Some("a function handle"),
        17 => Some("an opaque object (a string, table or timeseries: store its numbers as a double array)"),
        _ => Some("of an unknown class"),
    }
}

/// The name of a numeric class, for listings.
pub(super) fn class_name(class: u8) -> &'static str {
    match class {
        1 => "cell",
        2 => "struct",
        3 => "object",
        4 => "char",
        5 => "sparse",
        6 => "double",
        7 => "single",
        8 => "int8",
        9 => "uint8",
        10 => "int16",
        11 => "uint16",
        12 => "int32",
        13 => "uint32",
        14 => "int64",
        15 => "uint64",
        16 => "function handle",
        17 => "opaque",
        _ => "unknown class",
    }
}

/// One variable of a MAT-file as walked: its element's header fields and its contents.
#[derive(Debug, Clone)]
pub(super) struct Variable {
    /// The variable's name.
    pub(super) name: String,
    /// Its MATLAB class (`mxDOUBLE_CLASS` = 6, …).
    pub(super) class: u8,
    /// Whether it has an imaginary part.
    pub(super) complex: bool,
    /// Its dimensions (at least two).
    pub(super) dims: Vec<usize>,
    /// Its `miMATRIX` element's contents, inflated if it was compressed.
    pub(super) body: Vec<u8>,
    /// The class name of an object (`mxOBJECT_CLASS` 3, `mxOPAQUE_CLASS` 17: `timeseries`,
    /// `string`, …); `None` for the other classes.
    pub(super) class_name: Option<String>,
    /// The byte of `body` where its data begin, after the name (and an object's class name):
    /// a struct's field names and fields.
    pub(super) data_at: usize,
}

/// A MAT-file as walked: its 128-byte header and its variables.
#[derive(Debug)]
pub(super) struct Contents {
    /// The header as in the file (text, subsystem offset, version, byte order).
    pub(super) header: Vec<u8>,
    /// Whether the file is big-endian (`MI`).
    pub(super) big_endian: bool,
    /// The variables in file order.
    pub(super) variables: Vec<Variable>,
}

impl Contents {
    /// The variable called `name` (the first, should a file have two).
    pub(super) fn find(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The variables, with shape and class, for messages.
    pub(super) fn listing(&self) -> String {
        if self.variables.is_empty() {
            return "no variables".to_string();
        }
        list(self.variables.iter().filter(|v| !v.name.is_empty()))
    }

    /// The 32-bit word at `bytes[at..at + 4]` in the file's byte order; `None` past the end.
    pub(super) fn u32(&self, bytes: &[u8], at: usize) -> Option<u32> {
        word(bytes, at, self.big_endian)
    }
}

/// Variables (or a struct's fields) with shape and class, for messages: the first 20.
pub(super) fn list<'a>(variables: impl Iterator<Item = &'a Variable>) -> String {
    let all: Vec<&Variable> = variables.collect();
    if all.is_empty() {
        return "no variables".to_string();
    }
    let mut shown: Vec<String> = all.iter().take(20).map(|v| format!("`{}` ({})", v.name, v.what())).collect();
    if all.len() > 20 {
        shown.push(format!("and {} more", all.len() - 20));
    }
    shown.join(", ")
}

impl Variable {
    /// Its shape and class for listings: `1000×1 double`, `1×1 struct`, `1×1 timeseries object`.
    pub(super) fn what(&self) -> String {
        let complex = if self.complex { " complex" } else { "" };
        match &self.class_name {
            Some(c) => format!("{} {c} object", shape(&self.dims)),
            None => format!("{} {}{complex}", shape(&self.dims), class_name(self.class)),
        }
    }
}

/// The 32-bit word at `bytes[at..at + 4]`, big- or little-endian; `None` past the end.
fn word(bytes: &[u8], at: usize, big_endian: bool) -> Option<u32> {
    let b: [u8; 4] = bytes.get(at..at.checked_add(4)?)?.try_into().ok()?;
    Some(if big_endian { u32::from_be_bytes(b) } else { u32::from_le_bytes(b) })
}

/// `n` rounded up to a multiple of 8.
fn pad8(n: usize) -> usize {
    n.div_ceil(8) * 8
}

/// `miMATRIX`, the data type of a variable's element.
const MI_MATRIX: u32 = 14;

/// `miCOMPRESSED`, a zlib stream holding one `miMATRIX` element.
const MI_COMPRESSED: u32 = 15;

/// Walks a Level 5 MAT-file: the header, then each variable's element (inflating compressed
/// ones) and the flags, dimensions and name at its start. `Err` with the message (without the
/// file's name).
pub(super) fn scan(bytes: &[u8]) -> Result<Contents, String> {
    if bytes.len() < 128 {
        return Err(format!(
            "not a MAT-file: {} bytes, shorter than the 128-byte header of a Level 5 MAT-file (truncated?)",
            bytes.len()
        ));
    }
    let text = String::from_utf8_lossy(&bytes[..116]);
    if text.starts_with("MATLAB 7.3") || bytes.get(512..520) == Some(b"\x89HDF\r\n\x1a\n") {
        return Err("a MATLAB 7.3 (HDF5) MAT-file, which is not read: save it as a Level 5 file (`save(file, '-v7')`)"
            .to_string());
    }
    let big_endian = match &bytes[126..128] {
        b"IM" => false,
        b"MI" => true,
        _ if bytes[..128].iter().all(|b| b.is_ascii_graphic() || b.is_ascii_whitespace()) => {
            return Err("not a MAT-file but text: a CSV log is read without --mat (and not named *.mat)".to_string());
        }
        _ => {
            return Err(
                "not a Level 5 MAT-file: its header has no byte-order mark (`IM` or `MI` at byte 126); a Level 4 \
                 MAT-file or another format? (save it with `save(file, '-v7')`)"
                    .to_string(),
            );
        }
    };
    let version = u16::from_le_bytes([bytes[124], bytes[125]]);
    let version = if big_endian { version.swap_bytes() } else { version };
    if version != 0x0100 || bytes[..4].contains(&0) {
        return Err(format!(
            "not a Level 5 MAT-file: header version 0x{version:04x} (a Level 5 file has 0x0100; save it with \
             `save(file, '-v7')`)"
        ));
    }
    let mut contents = Contents { header: bytes[..128].to_vec(), big_endian, variables: Vec::new() };
    let mut at = 128;
    let mut inflated = 0u64;
    while at < bytes.len() {
        let rest = &bytes[at..];
        if rest.len() < 8 {
            if rest.iter().all(|&b| b == 0) {
                break;
            }
            return Err(format!(
                "truncated or corrupt: {} stray bytes at byte {at}, too few for an element",
                rest.len()
            ));
        }
        let (Some(kind), Some(n)) = (contents.u32(bytes, at), contents.u32(bytes, at + 4)) else { break };
        let n = n as usize;
        let end = at + 8 + n;
        if end > bytes.len() {
            return Err(format!(
                "truncated: the element at byte {at} declares {n} bytes, but the file ends {} bytes after its start",
                bytes.len() - at - 8
            ));
        }
        let data = &bytes[at + 8..end];
        let (body, next) = match kind {
            MI_MATRIX => (data.to_vec(), (at + 8 + pad8(n)).min(bytes.len())),
            MI_COMPRESSED => {
                let limit = MAX_INFLATED_BYTES - inflated;
                let mut out = Vec::new();
                let result = libflate::zlib::Decoder::new(data).and_then(|d| d.take(limit + 1).read_to_end(&mut out));
                if result.is_err() {
                    return Err(format!(
                        "corrupt: the compressed variable at byte {at} does not inflate (its zlib stream is damaged \
                         or cut short)"
                    ));
                }
                inflated += out.len() as u64;
                if inflated > MAX_INFLATED_BYTES {
                    return Err(format!("its variables inflate to more than {MAX_INFLATED_BYTES} bytes"));
                }
                let (Some(inner), Some(m)) = (contents.u32(&out, 0), contents.u32(&out, 4)) else {
                    return Err(format!("corrupt: the compressed variable at byte {at} inflates to too few bytes"));
                };
                if inner != MI_MATRIX {
                    return Err(format!(
                        "corrupt: the compressed element at byte {at} holds data of type {inner}, not a variable"
                    ));
                }
                let m = m as usize;
                let Some(body) = out.get(8..8 + m) else {
                    return Err(format!(
                        "truncated: the compressed variable at byte {at} declares {m} bytes but inflates to {}",
                        out.len() - 8
                    ));
                };
                (body.to_vec(), end)
            }
            other => {
                return Err(format!(
                    "corrupt: the element at byte {at} is of data type {other}, not a variable (miMATRIX {MI_MATRIX} \
                     or miCOMPRESSED {MI_COMPRESSED})"
                ));
            }
        };
        if !body.is_empty() {
            let var = variable(&contents, body).map_err(|m| format!("corrupt: the variable at byte {at}: {m}"))?;
            contents.variables.push(var);
        }
        at = next;
    }
    Ok(contents)
}

/// The flags, dimensions and name at the start of a variable's contents `body` (and the class
/// name of an object; an opaque object, `mxOPAQUE_CLASS`, has no dimensions of its own: 1×1).
pub(super) fn variable(contents: &Contents, body: Vec<u8>) -> Result<Variable, String> {
    let u32_at = |at: usize| contents.u32(&body, at).ok_or_else(|| "its contents end early".to_string());
    // Array flags: miUINT32, 8 bytes: flags and class, nzmax.
    if u32_at(0)? != 6 || u32_at(4)? != 8 {
        return Err("its array flags are missing".into());
    }
    let flags = u32_at(8)?;
    let class = (flags & 0xff) as u8;
    let complex = flags & 0x0800 != 0;
    if class == 17 {
        // Its name, type system (`MCOS`) and class name, then the object's data.
        let (name, at) = int8_string(contents, &body, 16).map_err(|m| format!("its name {m}"))?;
        let (_, at) = int8_string(contents, &body, at).map_err(|m| format!("its type system {m}"))?;
        let (class_name, at) = int8_string(contents, &body, at).map_err(|m| format!("its class name {m}"))?;
        return Ok(Variable {
            name,
            class,
            complex,
            dims: vec![1, 1],
            body,
            class_name: Some(class_name),
            data_at: at,
        });
    }
    // Dimensions: miINT32, at least two.
    if u32_at(16)? != 5 {
        return Err("its dimensions are missing".into());
    }
    let n = u32_at(20)? as usize;
    if n < 8 || n % 4 != 0 || 24 + n > body.len() {
        return Err(format!("its dimensions take {n} bytes"));
    }
    let mut dims = Vec::new();
    let mut total = 1usize;
    for k in 0..n / 4 {
        let d = u32_at(24 + 4 * k)? as i32;
        let d = usize::try_from(d).map_err(|_| format!("dimension {} is {d}", k + 1))?;
        total = total.checked_mul(d).filter(|&t| t <= body.len()).ok_or("its dimensions exceed its data")?;
        dims.push(d);
    }
    let (name, mut data_at) = int8_string(contents, &body, 24 + pad8(n)).map_err(|m| format!("its name {m}"))?;
    let mut class_name = None;
    if class == 3 {
        let (c, at) = int8_string(contents, &body, data_at).map_err(|m| format!("its class name {m}"))?;
        class_name = Some(c);
        data_at = at;
    }
    Ok(Variable { name, class, complex, dims, body, class_name, data_at })
}

/// The `miINT8` text element at `body[at..]` (a name), in the small element format when at most
/// 4 bytes, and the byte after it; `Err` with what is wrong with it.
fn int8_string(contents: &Contents, body: &[u8], at: usize) -> Result<(String, usize), String> {
    let tag = contents.u32(body, at).ok_or("is cut short")?;
    let (text, next) = if tag >> 16 != 0 {
        let len = (tag >> 16) as usize;
        if tag & 0xffff != 1 || len > 4 {
            return Err("is malformed".into());
        }
        (body.get(at + 4..at + 4 + len).ok_or("is cut short")?, at + 8)
    } else {
        if tag != 1 {
            return Err("is malformed".into());
        }
        let len = contents.u32(body, at + 4).ok_or("is cut short")? as usize;
        let end = (at + 8).checked_add(len).ok_or("is malformed")?;
        (body.get(at + 8..end).ok_or("is cut short")?, at + 8 + pad8(len))
    };
    Ok((String::from_utf8_lossy(text).into_owned(), next))
}

/// The fields of a struct (or a MATLAB object of class `mxOBJECT_CLASS`) `var`: their names,
/// and for each element of the struct array (column-major), one variable per field named as
/// the field. `Err` with what is wrong (without the file or the variable).
pub(super) fn fields(contents: &Contents, var: &Variable) -> Result<(Vec<String>, Vec<Vec<Variable>>), String> {
    let body = &var.body;
    let u32_at = |at: usize| contents.u32(body, at).ok_or_else(|| "its fields are cut short".to_string());
    // The longest field name's length: miINT32, in the small element format as MATLAB writes it.
    let mut at = var.data_at;
    let tag = u32_at(at)?;
    let width = if tag == (4 << 16) | 5 {
        at += 8;
        u32_at(at - 4)? as usize
    } else if tag == 5 && u32_at(at + 4)? == 4 {
        at += 16;
        u32_at(at - 8)? as usize
    } else {
        return Err("its field names' length is missing".into());
    };
    // The names, each `width` bytes padded with NUL.
    if u32_at(at)? != 1 && u32_at(at)? & 0xffff != 1 {
        return Err("its field names are missing".into());
    }
    let (names, next) = if u32_at(at)? >> 16 != 0 {
        let len = (u32_at(at)? >> 16) as usize;
        (body.get(at + 4..at + 4 + len).ok_or("its field names are cut short")?, at + 8)
    } else {
        let len = u32_at(at + 4)? as usize;
        let end = (at + 8).checked_add(len).ok_or("its field names are malformed")?;
        (body.get(at + 8..end).ok_or("its field names are cut short")?, at + 8 + pad8(len))
    };
    let names: Vec<String> = if width == 0 {
        Vec::new()
    } else {
        names
            .chunks(width)
            .map(|c| String::from_utf8_lossy(c.split(|&b| b == 0).next().unwrap_or_default()).into_owned())
            .collect()
    };
    at = next;
    let count: usize = var.dims.iter().product();
    let mut elements = Vec::new();
    for _ in 0..count {
        let mut element = Vec::new();
        for name in &names {
            if u32_at(at)? != MI_MATRIX {
                return Err(format!("its field `{name}` is not a MATLAB array"));
            }
            let n = u32_at(at + 4)? as usize;
            let end = (at + 8).checked_add(n).ok_or("its fields are malformed")?;
            let sub = body.get(at + 8..end).ok_or_else(|| format!("its field `{name}` is cut short"))?;
            let mut field = if n == 0 {
                // An empty field ([]): MATLAB writes no array at all.
                Variable {
                    name: String::new(),
                    class: 6,
                    complex: false,
                    dims: vec![0, 0],
                    body: Vec::new(),
                    class_name: None,
                    data_at: 0,
                }
            } else {
                variable(contents, sub.to_vec()).map_err(|m| format!("its field `{name}`: {m}"))?
            };
            field.name.clone_from(name);
            element.push(field);
            at = end.div_ceil(8) * 8;
        }
        elements.push(element);
    }
    Ok((names, elements))
}

/// The numbers of a numeric variable, decoded by the `matfile` crate from a MAT-file made of
/// the original header and this one variable, uncompressed. `Err` with the message.
pub(super) fn decode(contents: &Contents, var: &Variable) -> Result<Vec<f64>, String> {
    let mut file = contents.header.clone();
    // A struct's field has an empty name, which the crate refuses: it is decoded as `v`.
    let named;
    let body = if var.class_name.is_none() && var.data_at > 0 {
        let name_at = 24 + pad8(4 * var.dims.len());
        let tag = if contents.big_endian { (1u32 << 16 | 1).to_be_bytes() } else { (1u32 << 16 | 1).to_le_bytes() };
        let mut b = var.body.get(..name_at).ok_or("its contents end early")?.to_vec();
        b.extend_from_slice(&tag);
        b.extend_from_slice(b"v\0\0\0");
        b.extend_from_slice(var.body.get(var.data_at..).ok_or("its contents end early")?);
        named = b;
        &named
    } else {
        &var.body
    };
    let tag = |v: u32| if contents.big_endian { v.to_be_bytes() } else { v.to_le_bytes() };
    file.extend_from_slice(&tag(MI_MATRIX));
    let len = u32::try_from(body.len()).map_err(|_| "too large".to_string())?;
    file.extend_from_slice(&tag(len));
    let start = file.len();
    file.extend_from_slice(body);
    file.resize(128 + 8 + pad8(body.len()), 0);
    if var.class == 12 {
        // matfile 0.5 expects the elements of an int32 variable to be stored as uint32 and
        // refuses the int32 ones MATLAB and scipy write: the variable is decoded as int64,
        // which holds every int32 exactly. The class is the first byte (little-endian) or the
        // fourth (big-endian) of the array flags' value, at byte 8 of the contents.
        file[start + if contents.big_endian { 11 } else { 8 }] = 14;
    }
    let bad = || {
        format!(
            "its data are corrupt: they do not match its class ({}) and shape ({})",
            class_name(var.class),
            shape(&var.dims)
        )
    };
    // The crate reads what this module has walked; a panic in it on a malformed variable is
    // still an error here, not a crash.
    let parsed = std::panic::catch_unwind(|| matfile::MatFile::parse(file.as_slice())).map_err(|_| bad())?;
    let parsed = parsed.map_err(|_| bad())?;
    let array = parsed.arrays().first().ok_or_else(bad)?;
    use matfile::NumericData as D;
    let values: Vec<f64> = match array.data() {
        D::Double { real, .. } => real.clone(),
        D::Single { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::Int8 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::UInt8 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::Int16 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::UInt16 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::Int32 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::UInt32 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::Int64 { real, .. } => real.iter().map(|&x| x as f64).collect(),
        D::UInt64 { real, .. } => real.iter().map(|&x| x as f64).collect(),
    };
    if values.len() != var.dims.iter().product::<usize>() {
        return Err(bad());
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arbitrary_bytes_are_errors_not_panics() {
        // A valid header followed by pseudo-random bytes, and every truncation of a small file.
        let mut header = b"MATLAB 5.0 MAT-file".to_vec();
        header.resize(124, b' ');
        header.extend_from_slice(&[0, 1, b'I', b'M']);
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        for len in 0..600 {
            let mut bytes = header.clone();
            for _ in 0..len {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                bytes.push(if len % 3 == 0 { (x % 20) as u8 } else { x as u8 });
            }
            if let Ok(c) = scan(&bytes) {
                for v in &c.variables {
                    let _ = decode(&c, v);
                    if let Ok((_, elements)) = fields(&c, v) {
                        for f in elements.iter().flatten() {
                            let _ = decode(&c, f);
                            let _ = fields(&c, f);
                        }
                    }
                }
            }
        }
    }
}
