//! The parameter section: groups of typed, multi-dimensional parameters.

use super::bytes::array;
use super::{err_syntax, err_truncated, Processor};
use crate::{Location, Result};

/// The element type of a parameter, as the file codes it (−1, 1, 2, 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamType {
    /// −1: characters (the first dimension is the string length).
    Char,
    /// 1: bytes.
    Byte,
    /// 2: 16-bit signed integers.
    Int16,
    /// 4: 32-bit floats.
    Float,
}

impl ParamType {
    fn from_code(code: i8) -> Option<Self> {
        match code {
            -1 => Some(ParamType::Char),
            1 => Some(ParamType::Byte),
            2 => Some(ParamType::Int16),
            4 => Some(ParamType::Float),
            _ => None,
        }
    }

    /// The code the file uses (−1, 1, 2, 4).
    pub fn code(self) -> i8 {
        match self {
            ParamType::Char => -1,
            ParamType::Byte => 1,
            ParamType::Int16 => 2,
            ParamType::Float => 4,
        }
    }

    /// Bytes per element.
    pub fn size(self) -> usize {
        match self {
            ParamType::Char | ParamType::Byte => 1,
            ParamType::Int16 => 2,
            ParamType::Float => 4,
        }
    }
}

/// A parameter's elements, decoded from the file's byte order (so they no longer
/// depend on the processor type), in file order: the first dimension varies fastest.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamData {
    /// Characters (type −1), as stored.
    Char(Vec<u8>),
    /// Bytes (type 1).
    Byte(Vec<u8>),
    /// 16-bit integers (type 2).
    Int16(Vec<i16>),
    /// Floats (type 4).
    Float(Vec<f32>),
}

impl ParamData {
    /// Number of elements.
    pub fn len(&self) -> usize {
        match self {
            ParamData::Char(v) | ParamData::Byte(v) => v.len(),
            ParamData::Int16(v) => v.len(),
            ParamData::Float(v) => v.len(),
        }
    }

    /// No elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The element type.
    pub fn kind(&self) -> ParamType {
        match self {
            ParamData::Char(_) => ParamType::Char,
            ParamData::Byte(_) => ParamType::Byte,
            ParamData::Int16(_) => ParamType::Int16,
            ParamData::Float(_) => ParamType::Float,
        }
    }
}

/// One parameter of a group.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Name as stored (upper case by convention).
    pub name: String,
    /// Description text.
    pub description: String,
    /// The file marks it locked (negative name length).
    pub locked: bool,
    /// Dimensions, first varying fastest; empty for a scalar.
    pub dims: Vec<usize>,
    /// The elements.
    pub data: ParamData,
}

impl Parameter {
    /// A parameter with the given dimensions; `data` must hold their product of elements
    /// (one for a scalar).
    pub fn new(name: &str, dims: Vec<usize>, data: ParamData) -> Self {
        Parameter {
            name: name.to_string(),
            description: String::new(),
            locked: false,
            dims,
            data,
        }
    }

    /// A scalar 16-bit integer.
    pub fn int(name: &str, v: i16) -> Self {
        Self::new(name, Vec::new(), ParamData::Int16(vec![v]))
    }

    /// A scalar float.
    pub fn float(name: &str, v: f32) -> Self {
        Self::new(name, Vec::new(), ParamData::Float(vec![v]))
    }

    /// A 1-D float array.
    pub fn floats(name: &str, v: Vec<f32>) -> Self {
        Self::new(name, vec![v.len()], ParamData::Float(v))
    }

    /// A 1-D integer array.
    pub fn ints(name: &str, v: Vec<i16>) -> Self {
        Self::new(name, vec![v.len()], ParamData::Int16(v))
    }

    /// One string (dimension = its length).
    pub fn string(name: &str, s: &str) -> Self {
        Self::new(name, vec![s.len()], ParamData::Char(s.as_bytes().to_vec()))
    }

    /// A list of strings padded with spaces to the longest (at least 1 character).
    pub fn strings<S: AsRef<str>>(name: &str, list: &[S]) -> Self {
        let width = list
            .iter()
            .map(|s| s.as_ref().len())
            .max()
            .unwrap_or(0)
            .max(1);
        let mut bytes = Vec::with_capacity(width * list.len());
        for s in list {
            let s = s.as_ref().as_bytes();
            bytes.extend_from_slice(s);
            bytes.resize(bytes.len() + (width - s.len()), b' ');
        }
        Self::new(name, vec![width, list.len()], ParamData::Char(bytes))
    }

    /// The element type.
    pub fn kind(&self) -> ParamType {
        self.data.kind()
    }

    /// Element index of a multi-dimensional subscript (0-based, first dimension fastest);
    /// `None` when it is outside the dimensions. A scalar takes `&[]` or `&[0]`.
    pub fn index(&self, subscript: &[usize]) -> Option<usize> {
        if self.dims.is_empty() {
            return subscript.iter().all(|&i| i == 0).then_some(0);
        }
        if subscript.len() > self.dims.len() {
            return None;
        }
        let mut index = 0usize;
        let mut stride = 1usize;
        for (k, &d) in self.dims.iter().enumerate() {
            let i = subscript.get(k).copied().unwrap_or(0);
            if i >= d {
                return None;
            }
            index = index.checked_add(i.checked_mul(stride)?)?;
            stride = stride.checked_mul(d)?;
        }
        Some(index)
    }

    /// Character data as strings: the first dimension is the length of each string, the
    /// others (flattened, first fastest) count the strings. Trailing spaces and NULs are
    /// trimmed; bytes that are not UTF-8 are read as Latin-1. Non-character data gives an
    /// empty list.
    pub fn strings_value(&self) -> Vec<String> {
        let ParamData::Char(bytes) = &self.data else {
            return Vec::new();
        };
        let width = match self.dims.first() {
            None => return vec![text(bytes)],
            Some(&w) => w,
        };
        if width == 0 {
            // Zero-length strings (e.g. Phoenix's POINT:DESCRIPTIONS): one empty string
            // per entry of the other dimensions (capped; there is no data to hold).
            let count = self
                .dims
                .iter()
                .skip(1)
                .try_fold(1usize, |a, &d| a.checked_mul(d))
                .unwrap_or(0)
                .min(65_536);
            return vec![String::new(); count];
        }
        bytes.chunks(width).map(text).collect()
    }

    /// The first string (see [`Parameter::strings_value`]).
    pub fn string_value(&self) -> Option<String> {
        self.strings_value().into_iter().next()
    }

    /// Numbers as `f64` (bytes are unsigned, integers signed); `None` for characters.
    pub fn floats_value(&self) -> Option<Vec<f64>> {
        match &self.data {
            ParamData::Char(_) => None,
            ParamData::Byte(v) => Some(v.iter().map(|&x| f64::from(x)).collect()),
            ParamData::Int16(v) => Some(v.iter().map(|&x| f64::from(x)).collect()),
            ParamData::Float(v) => Some(v.iter().map(|&x| f64::from(x)).collect()),
        }
    }

    /// Numbers as integers: floats are rounded (some writers store integer parameters
    /// as floats); `None` for characters or a non-finite float.
    pub fn ints_value(&self) -> Option<Vec<i64>> {
        match &self.data {
            ParamData::Char(_) => None,
            ParamData::Byte(v) => Some(v.iter().map(|&x| i64::from(x)).collect()),
            ParamData::Int16(v) => Some(v.iter().map(|&x| i64::from(x)).collect()),
            ParamData::Float(v) => v
                .iter()
                .map(|&x| x.is_finite().then(|| x.round() as i64))
                .collect(),
        }
    }

    /// The first number as `f64`.
    pub fn float_value(&self) -> Option<f64> {
        self.floats_value()?.first().copied()
    }

    /// The first number as an integer.
    pub fn int_value(&self) -> Option<i64> {
        self.ints_value()?.first().copied()
    }

    /// The element at a multi-dimensional subscript as `f64`.
    pub fn float_at(&self, subscript: &[usize]) -> Option<f64> {
        let i = self.index(subscript)?;
        self.floats_value()?.get(i).copied()
    }
}

fn text(bytes: &[u8]) -> String {
    let s = match std::str::from_utf8(bytes) {
        Ok(s) => s.to_string(),
        Err(_) => bytes.iter().map(|&b| char::from(b)).collect(),
    };
    s.trim_end_matches([' ', '\0']).trim_start().to_string()
}

/// A parameter group.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Group number (the positive value of the file's negative id).
    pub id: u8,
    /// Name as stored.
    pub name: String,
    /// Description text.
    pub description: String,
    /// The file marks it locked.
    pub locked: bool,
    /// Its parameters in file order.
    pub parameters: Vec<Parameter>,
}

impl Group {
    /// A new empty group.
    pub fn new(id: u8, name: &str) -> Self {
        Group {
            id,
            name: name.to_string(),
            description: String::new(),
            locked: false,
            parameters: Vec::new(),
        }
    }

    /// The parameter called `name` (case-insensitive).
    pub fn get(&self, name: &str) -> Option<&Parameter> {
        self.parameters
            .iter()
            .find(|p| p.name.eq_ignore_ascii_case(name))
    }

    /// Adds or replaces a parameter.
    pub fn set(&mut self, p: Parameter) {
        match self
            .parameters
            .iter_mut()
            .find(|q| q.name.eq_ignore_ascii_case(&p.name))
        {
            Some(q) => *q = p,
            None => self.parameters.push(p),
        }
    }

    /// Removes a parameter if present.
    pub fn remove(&mut self, name: &str) {
        self.parameters
            .retain(|p| !p.name.eq_ignore_ascii_case(name));
    }
}

/// All groups of a file's parameter section.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Parameters {
    /// Groups in file order.
    pub groups: Vec<Group>,
}

impl Parameters {
    /// The group called `name` (case-insensitive).
    pub fn group(&self, name: &str) -> Option<&Group> {
        self.groups
            .iter()
            .find(|g| g.name.eq_ignore_ascii_case(name))
    }

    /// The group called `name`, created (with the next free id) if absent.
    pub fn group_mut(&mut self, name: &str) -> &mut Group {
        let pos = match self
            .groups
            .iter()
            .position(|g| g.name.eq_ignore_ascii_case(name))
        {
            Some(i) => i,
            None => {
                let id = (1..=127u8)
                    .find(|i| self.groups.iter().all(|g| g.id != *i))
                    .unwrap_or(127);
                self.groups.push(Group::new(id, name));
                self.groups.len() - 1
            }
        };
        &mut self.groups[pos]
    }

    /// `GROUP:NAME` (case-insensitive).
    pub fn get(&self, group: &str, name: &str) -> Option<&Parameter> {
        self.group(group)?.get(name)
    }

    /// The strings of `GROUP:NAME` followed by those of its continuations `NAME2`,
    /// `NAME3`, … (used by `POINT:LABELS` and friends when there are more than 255).
    pub fn strings(&self, group: &str, name: &str) -> Vec<String> {
        let mut out = match self.get(group, name) {
            Some(p) => p.strings_value(),
            None => return Vec::new(),
        };
        for k in 2.. {
            match self.get(group, &format!("{name}{k}")) {
                Some(p) => out.extend(p.strings_value()),
                None => break,
            }
        }
        out
    }

    /// The first string of `GROUP:NAME`.
    pub fn string(&self, group: &str, name: &str) -> Option<String> {
        self.get(group, name)?.string_value()
    }

    /// Numbers of `GROUP:NAME` as `f64`.
    pub fn floats(&self, group: &str, name: &str) -> Option<Vec<f64>> {
        self.get(group, name)?.floats_value()
    }

    /// Numbers of `GROUP:NAME` as integers (floats rounded).
    pub fn ints(&self, group: &str, name: &str) -> Option<Vec<i64>> {
        self.get(group, name)?.ints_value()
    }

    /// The first number of `GROUP:NAME` as `f64`.
    pub fn float(&self, group: &str, name: &str) -> Option<f64> {
        self.get(group, name)?.float_value()
    }

    /// The first number of `GROUP:NAME` as an integer.
    pub fn int(&self, group: &str, name: &str) -> Option<i64> {
        self.get(group, name)?.int_value()
    }
}

/// Parses the parameter section starting at byte `start` (its 4-byte header first).
/// `nblocks` is the section's declared size in blocks (0 = unknown).
pub(crate) fn parse(
    bytes: &[u8],
    start: usize,
    nblocks: usize,
    proc: Processor,
    warnings: &mut Vec<String>,
) -> Result<(Parameters, usize)> {
    let section_end = (nblocks > 0).then_some(start + nblocks * 512);
    let mut chain_end = start + 4;
    let mut groups: Vec<Group> = Vec::new();
    // Parameters may precede their group: keep them and attach at the end.
    let mut orphans: Vec<(u8, Parameter, usize)> = Vec::new();
    let mut at = start + 4;
    loop {
        let head: [u8; 2] = match array(bytes, at) {
            Some(h) => h,
            None => {
                return Err(err_truncated(
                    at,
                    "parameter entry (name length and id)",
                    2,
                    bytes.len().saturating_sub(at),
                ))
            }
        };
        let name_len_code = head[0] as i8;
        let id = head[1] as i8;
        if name_len_code == 0 || id == 0 {
            break; // end of the section
        }
        let locked = name_len_code < 0;
        let name_len = usize::from(name_len_code.unsigned_abs());
        let name_at = at + 2;
        let name_bytes = bytes.get(name_at..name_at + name_len).ok_or_else(|| {
            err_truncated(
                name_at,
                "parameter name",
                name_len,
                bytes.len().saturating_sub(name_at),
            )
        })?;
        let name = text(name_bytes);
        let ptr_at = name_at + name_len;
        let ptr = array::<2>(bytes, ptr_at)
            .map(|b| proc.i16(b))
            .ok_or_else(|| {
                err_truncated(
                    ptr_at,
                    "next-entry offset",
                    2,
                    bytes.len().saturating_sub(ptr_at),
                )
            })?;
        let body = ptr_at + 2;
        // Read the entry's content first: where it ends checks the pointer.
        let end = if id < 0 {
            let (description, end) = read_description(bytes, body, &name)?;
            let gid = id.unsigned_abs();
            if groups.iter().any(|g| g.id == gid) {
                warnings.push(format!(
                    "parameter section: group id {gid} ('{name}') appears twice; the parameters of both are merged"
                ));
            } else {
                groups.push(Group {
                    id: gid,
                    name: name.clone(),
                    description,
                    locked,
                    parameters: Vec::new(),
                });
            }
            end
        } else {
            let (p, end) = read_parameter(bytes, body, name.clone(), locked, proc)?;
            orphans.push((id as u8, p, at));
            end
        };
        chain_end = chain_end.max(end);
        if ptr == 0 {
            break; // the last entry
        }
        if ptr < 0 {
            return Err(err_syntax(
                Location::Byte(ptr_at as u64),
                format!("entry '{name}': next-entry offset {ptr} points backwards"),
            ));
        }
        let target = ptr_at + ptr as usize;
        let outside_section = section_end.is_some_and(|e| target >= e);
        if target >= bytes.len() || outside_section {
            // A pointer written in the other byte order (C3D.org sample_02/sgi_*.c3d has
            // one): its swapped value lands exactly where the entry ends.
            let swapped = ptr_at + usize::from(ptr.swap_bytes() as u16);
            if swapped == end {
                warnings.push(format!(
                    "parameter section byte {ptr_at}: the next-entry offset of '{name}' is written in the wrong byte order ({ptr}); {} is used",
                    end - ptr_at
                ));
                at = end;
                continue;
            }
            if target >= bytes.len() {
                return Err(err_syntax(
                    Location::Byte(ptr_at as u64),
                    format!(
                        "entry '{name}': next-entry offset {ptr} points to byte {target}, outside the file ({} bytes)",
                        bytes.len()
                    ),
                ));
            }
        }
        at = target;
    }
    if let Some(e) = section_end {
        if chain_end > e {
            warnings.push(format!(
                "the parameter section declares {nblocks} blocks (to byte {e}) but its entries run to byte {chain_end}; all entries are read"
            ));
        }
    }
    for (gid, p, at) in orphans {
        match groups.iter_mut().find(|g| g.id == gid) {
            Some(g) => {
                if p.kind() == ParamType::Char
                    && p.dims.first() == Some(&0)
                    && p.dims.iter().skip(1).any(|&d| d > 0)
                {
                    warnings.push(format!(
                        "{}:{} has strings of length 0 (dimensions {:?}); they are read as empty",
                        g.name, p.name, p.dims
                    ));
                }
                g.parameters.push(p)
            }
            None => warnings.push(format!(
                "parameter section: parameter '{}' at byte {at} belongs to group {gid}, which does not exist; it is ignored",
                p.name
            )),
        }
    }
    Ok((Parameters { groups }, chain_end))
}

fn read_description(bytes: &[u8], at: usize, name: &str) -> Result<(String, usize)> {
    let len = usize::from(
        *bytes
            .get(at)
            .ok_or_else(|| err_truncated(at, &format!("description length of '{name}'"), 1, 0))?,
    );
    let d = bytes.get(at + 1..at + 1 + len).ok_or_else(|| {
        err_truncated(
            at + 1,
            &format!("description of '{name}'"),
            len,
            bytes.len().saturating_sub(at + 1),
        )
    })?;
    Ok((text(d), at + 1 + len))
}

fn read_parameter(
    bytes: &[u8],
    at: usize,
    name: String,
    locked: bool,
    proc: Processor,
) -> Result<(Parameter, usize)> {
    let [code, ndims] = array::<2>(bytes, at).ok_or_else(|| {
        err_truncated(
            at,
            &format!("type and dimensions of parameter '{name}'"),
            2,
            bytes.len().saturating_sub(at),
        )
    })?;
    let kind = ParamType::from_code(code as i8).ok_or_else(|| {
        err_syntax(
            Location::Byte(at as u64),
            format!(
                "parameter '{name}': type code {} is not −1, 1, 2 or 4",
                code as i8
            ),
        )
    })?;
    let dims_at = at + 2;
    let ndims = usize::from(ndims);
    let dims: Vec<usize> = bytes
        .get(dims_at..dims_at + ndims)
        .ok_or_else(|| {
            err_truncated(
                dims_at,
                &format!("dimensions of parameter '{name}'"),
                ndims,
                bytes.len().saturating_sub(dims_at),
            )
        })?
        .iter()
        .map(|&d| usize::from(d))
        .collect();
    // At most 255 dimensions of at most 255: the product can be huge, so check it
    // against the file before allocating.
    let count = dims
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .unwrap_or(usize::MAX);
    let data_at = dims_at + ndims;
    let nbytes = count.saturating_mul(kind.size());
    let raw = bytes
        .get(data_at..data_at.saturating_add(nbytes))
        .ok_or_else(|| {
            err_truncated(
                data_at,
                &format!("data of parameter '{name}'"),
                nbytes,
                bytes.len().saturating_sub(data_at),
            )
        })?;
    let data = match kind {
        ParamType::Char => ParamData::Char(raw.to_vec()),
        ParamType::Byte => ParamData::Byte(raw.to_vec()),
        ParamType::Int16 => ParamData::Int16(
            raw.chunks_exact(2)
                .map(|c| proc.i16([c[0], c[1]]))
                .collect(),
        ),
        ParamType::Float => ParamData::Float(
            raw.chunks_exact(4)
                .map(|c| proc.f32([c[0], c[1], c[2], c[3]]))
                .collect(),
        ),
    };
    let (description, end) = read_description(bytes, data_at + nbytes, &name)?;
    Ok((
        Parameter {
            name,
            description,
            locked,
            dims,
            data,
        },
        end,
    ))
}

/// Encodes the parameter section (Intel), starting with its 4-byte header, padded to
/// whole 512-byte blocks.
pub(crate) fn encode(params: &Parameters) -> std::result::Result<Vec<u8>, String> {
    let mut out = vec![0x01, 0x50, 0, 84];
    let mut entries: Vec<Vec<u8>> = Vec::new();
    for g in &params.groups {
        if g.id == 0 || g.id > 127 {
            return Err(format!("group '{}': id {} is not 1..=127", g.name, g.id));
        }
        let mut body = Vec::new();
        push_text(&mut body, &g.description, &g.name)?;
        entries.push(entry(&g.name, -(g.id as i8), g.locked, &body)?);
        for p in &g.parameters {
            let mut body = vec![p.kind().code() as u8];
            if p.dims.len() > 255 {
                return Err(format!("{}:{}: more than 255 dimensions", g.name, p.name));
            }
            body.push(p.dims.len() as u8);
            for &d in &p.dims {
                let d = u8::try_from(d)
                    .map_err(|_| format!("{}:{}: dimension {d} is over 255", g.name, p.name))?;
                body.push(d);
            }
            let count: usize = p.dims.iter().product();
            if count != p.data.len() {
                return Err(format!(
                    "{}:{}: dimensions hold {count} elements, data has {}",
                    g.name,
                    p.name,
                    p.data.len()
                ));
            }
            match &p.data {
                ParamData::Char(v) | ParamData::Byte(v) => body.extend_from_slice(v),
                ParamData::Int16(v) => v.iter().for_each(|x| body.extend(x.to_le_bytes())),
                ParamData::Float(v) => v.iter().for_each(|x| body.extend(x.to_le_bytes())),
            }
            push_text(&mut body, &p.description, &p.name)?;
            entries.push(entry(&p.name, g.id as i8, p.locked, &body)?);
        }
    }
    let n = entries.len();
    for (i, mut e) in entries.into_iter().enumerate() {
        if i + 1 == n {
            // Last entry: next-offset 0 ends the chain.
            let name_len = usize::from((e[0] as i8).unsigned_abs());
            e[2 + name_len] = 0;
            e[3 + name_len] = 0;
        }
        out.extend_from_slice(&e);
    }
    // Terminate with a zero name length in case a reader ignores the 0 pointer.
    out.extend_from_slice(&[0, 0]);
    let blocks = out.len().div_ceil(512);
    out.resize(blocks * 512, 0);
    out[2] =
        u8::try_from(blocks).map_err(|_| "the parameter section exceeds 255 blocks".to_string())?;
    Ok(out)
}

fn push_text(body: &mut Vec<u8>, s: &str, owner: &str) -> std::result::Result<(), String> {
    let len =
        u8::try_from(s.len()).map_err(|_| format!("'{owner}': description over 255 bytes"))?;
    body.push(len);
    body.extend_from_slice(s.as_bytes());
    Ok(())
}

fn entry(name: &str, id: i8, locked: bool, body: &[u8]) -> std::result::Result<Vec<u8>, String> {
    let len = name.len();
    if len == 0 || len > 127 || !name.is_ascii() {
        return Err(format!("name '{name}' must be 1..=127 ASCII characters"));
    }
    let mut e = Vec::with_capacity(4 + len + body.len());
    e.push(if locked {
        (-(len as i8)) as u8
    } else {
        len as u8
    });
    e.push(id as u8);
    e.extend_from_slice(name.as_bytes());
    let next =
        i16::try_from(body.len() + 2).map_err(|_| format!("parameter '{name}' is over 32 KB"))?;
    e.extend(next.to_le_bytes());
    e.extend_from_slice(body);
    Ok(e)
}
