//! Typed columns of attribute values: the eight scalar types of PLY.

/// The stored type of an attribute value (PLY's `char` … `double`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarType {
    /// `i8` (PLY `char`).
    I8,
    /// `u8` (PLY `uchar`).
    U8,
    /// `i16` (PLY `short`).
    I16,
    /// `u16` (PLY `ushort`).
    U16,
    /// `i32` (PLY `int`).
    I32,
    /// `u32` (PLY `uint`).
    U32,
    /// `f32` (PLY `float`).
    F32,
    /// `f64` (PLY `double`).
    F64,
}

impl ScalarType {
    /// The type of a PLY type name (`uchar`, `uint8`, `float32`, …).
    pub fn from_ply(name: &str) -> Option<ScalarType> {
        Some(match name {
            "char" | "int8" => ScalarType::I8,
            "uchar" | "uint8" => ScalarType::U8,
            "short" | "int16" => ScalarType::I16,
            "ushort" | "uint16" => ScalarType::U16,
            "int" | "int32" => ScalarType::I32,
            "uint" | "uint32" => ScalarType::U32,
            "float" | "float32" => ScalarType::F32,
            "double" | "float64" => ScalarType::F64,
            _ => return None,
        })
    }

    /// The PLY name written for this type.
    pub fn ply_name(self) -> &'static str {
        match self {
            ScalarType::I8 => "char",
            ScalarType::U8 => "uchar",
            ScalarType::I16 => "short",
            ScalarType::U16 => "ushort",
            ScalarType::I32 => "int",
            ScalarType::U32 => "uint",
            ScalarType::F32 => "float",
            ScalarType::F64 => "double",
        }
    }

    /// Bytes per value.
    pub fn size(self) -> usize {
        match self {
            ScalarType::I8 | ScalarType::U8 => 1,
            ScalarType::I16 | ScalarType::U16 => 2,
            ScalarType::I32 | ScalarType::U32 | ScalarType::F32 => 4,
            ScalarType::F64 => 8,
        }
    }

    /// True for `float` and `double`.
    pub fn is_float(self) -> bool {
        matches!(self, ScalarType::F32 | ScalarType::F64)
    }

    /// The value stored in `bytes` (at least [`size`](Self::size) long) as f64.
    #[inline]
    pub fn decode(self, bytes: &[u8], big_endian: bool) -> f64 {
        macro_rules! get {
            ($t:ty, $n:expr) => {{
                let mut raw = [0u8; $n];
                raw.copy_from_slice(&bytes[..$n]);
                (if big_endian { <$t>::from_be_bytes(raw) } else { <$t>::from_le_bytes(raw) }) as f64
            }};
        }
        match self {
            ScalarType::I8 => bytes[0] as i8 as f64,
            ScalarType::U8 => bytes[0] as f64,
            ScalarType::I16 => get!(i16, 2),
            ScalarType::U16 => get!(u16, 2),
            ScalarType::I32 => get!(i32, 4),
            ScalarType::U32 => get!(u32, 4),
            ScalarType::F32 => get!(f32, 4),
            ScalarType::F64 => get!(f64, 8),
        }
    }
}

/// Values of one type, row after row.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// `i8` values.
    I8(Vec<i8>),
    /// `u8` values.
    U8(Vec<u8>),
    /// `i16` values.
    I16(Vec<i16>),
    /// `u16` values.
    U16(Vec<u16>),
    /// `i32` values.
    I32(Vec<i32>),
    /// `u32` values.
    U32(Vec<u32>),
    /// `f32` values.
    F32(Vec<f32>),
    /// `f64` values.
    F64(Vec<f64>),
}

/// Runs `$body` with `$v` bound to the column's vector, whatever its type.
macro_rules! each {
    ($column:expr, $v:ident => $body:expr) => {
        match $column {
            Column::I8($v) => $body,
            Column::U8($v) => $body,
            Column::I16($v) => $body,
            Column::U16($v) => $body,
            Column::I32($v) => $body,
            Column::U32($v) => $body,
            Column::F32($v) => $body,
            Column::F64($v) => $body,
        }
    };
}

impl Column {
    /// An empty column of type `ty` with room for `capacity` values.
    pub fn with_capacity(ty: ScalarType, capacity: usize) -> Column {
        match ty {
            ScalarType::I8 => Column::I8(Vec::with_capacity(capacity)),
            ScalarType::U8 => Column::U8(Vec::with_capacity(capacity)),
            ScalarType::I16 => Column::I16(Vec::with_capacity(capacity)),
            ScalarType::U16 => Column::U16(Vec::with_capacity(capacity)),
            ScalarType::I32 => Column::I32(Vec::with_capacity(capacity)),
            ScalarType::U32 => Column::U32(Vec::with_capacity(capacity)),
            ScalarType::F32 => Column::F32(Vec::with_capacity(capacity)),
            ScalarType::F64 => Column::F64(Vec::with_capacity(capacity)),
        }
    }

    /// The type of the values.
    pub fn scalar_type(&self) -> ScalarType {
        match self {
            Column::I8(_) => ScalarType::I8,
            Column::U8(_) => ScalarType::U8,
            Column::I16(_) => ScalarType::I16,
            Column::U16(_) => ScalarType::U16,
            Column::I32(_) => ScalarType::I32,
            Column::U32(_) => ScalarType::U32,
            Column::F32(_) => ScalarType::F32,
            Column::F64(_) => ScalarType::F64,
        }
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        each!(self, v => v.len())
    }

    /// True when there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` as f64 (exact for every type).
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        match self {
            Column::F64(v) => v[i],
            Column::F32(v) => v[i] as f64,
            Column::I8(v) => v[i] as f64,
            Column::U8(v) => v[i] as f64,
            Column::I16(v) => v[i] as f64,
            Column::U16(v) => v[i] as f64,
            Column::I32(v) => v[i] as f64,
            Column::U32(v) => v[i] as f64,
        }
    }

    /// Appends `value`, converted to the column's type (`as` conversion: floats saturate
    /// and truncate when the column holds integers).
    #[inline]
    pub fn push(&mut self, value: f64) {
        match self {
            Column::I8(v) => v.push(value as i8),
            Column::U8(v) => v.push(value as u8),
            Column::I16(v) => v.push(value as i16),
            Column::U16(v) => v.push(value as u16),
            Column::I32(v) => v.push(value as i32),
            Column::U32(v) => v.push(value as u32),
            Column::F32(v) => v.push(value as f32),
            Column::F64(v) => v.push(value),
        }
    }

    /// Appends the value stored in `bytes` in the column's own type, bit for bit.
    #[inline]
    pub fn push_bytes(&mut self, bytes: &[u8], big_endian: bool) {
        macro_rules! take {
            ($v:expr, $t:ty, $n:expr) => {{
                let mut raw = [0u8; $n];
                raw.copy_from_slice(&bytes[..$n]);
                $v.push(if big_endian { <$t>::from_be_bytes(raw) } else { <$t>::from_le_bytes(raw) })
            }};
        }
        match self {
            Column::I8(v) => v.push(bytes[0] as i8),
            Column::U8(v) => v.push(bytes[0]),
            Column::I16(v) => take!(v, i16, 2),
            Column::U16(v) => take!(v, u16, 2),
            Column::I32(v) => take!(v, i32, 4),
            Column::U32(v) => take!(v, u32, 4),
            Column::F32(v) => take!(v, f32, 4),
            Column::F64(v) => take!(v, f64, 8),
        }
    }

    /// Appends value `i` as little-endian bytes.
    #[inline]
    pub fn write_le(&self, i: usize, out: &mut Vec<u8>) {
        each!(self, v => out.extend_from_slice(&v[i].to_le_bytes()))
    }

    /// Appends value `i` as text that reads back to the same value.
    #[inline]
    pub fn write_text(&self, i: usize, out: &mut Vec<u8>) {
        match self {
            Column::F32(v) => write_f32(v[i], out),
            Column::F64(v) => write_f64(v[i], out),
            Column::I8(v) => write_int(v[i] as i64, out),
            Column::U8(v) => write_int(v[i] as i64, out),
            Column::I16(v) => write_int(v[i] as i64, out),
            Column::U16(v) => write_int(v[i] as i64, out),
            Column::I32(v) => write_int(v[i] as i64, out),
            Column::U32(v) => write_int(v[i] as i64, out),
        }
    }

    /// Appends value `i` as text that reads back as f64 to the value widened to f64 (for the
    /// formats without types: a float32 is written with every digit of its f64 value).
    #[inline]
    pub fn write_text_f64(&self, i: usize, out: &mut Vec<u8>) {
        match self {
            Column::F32(v) => write_f64(v[i] as f64, out),
            other => other.write_text(i, out),
        }
    }

    /// The rows `rows` (of `width` values each), in that order.
    pub fn gather(&self, rows: &[u32], width: usize) -> Column {
        fn pick<T: Copy>(v: &[T], rows: &[u32], width: usize) -> Vec<T> {
            let mut out = Vec::with_capacity(rows.len() * width);
            for &r in rows {
                let r = r as usize * width;
                out.extend_from_slice(&v[r..r + width]);
            }
            out
        }
        match self {
            Column::I8(v) => Column::I8(pick(v, rows, width)),
            Column::U8(v) => Column::U8(pick(v, rows, width)),
            Column::I16(v) => Column::I16(pick(v, rows, width)),
            Column::U16(v) => Column::U16(pick(v, rows, width)),
            Column::I32(v) => Column::I32(pick(v, rows, width)),
            Column::U32(v) => Column::U32(pick(v, rows, width)),
            Column::F32(v) => Column::F32(pick(v, rows, width)),
            Column::F64(v) => Column::F64(pick(v, rows, width)),
        }
    }

    /// Appends `count` zeros.
    pub fn pad(&mut self, count: usize) {
        each!(self, v => v.resize(v.len() + count, Default::default()))
    }
}

/// Appends the shortest text of `x` that reads back to it.
#[inline]
pub(crate) fn write_f64(x: f64, out: &mut Vec<u8>) {
    let mut buffer = ryu::Buffer::new();
    out.extend_from_slice(buffer.format(x).as_bytes());
}

/// Appends the shortest text of `x` that reads back to it as f32.
#[inline]
pub(crate) fn write_f32(x: f32, out: &mut Vec<u8>) {
    let mut buffer = ryu::Buffer::new();
    out.extend_from_slice(buffer.format(x).as_bytes());
}

/// Appends the decimal text of `x`.
#[inline]
pub(crate) fn write_int(x: i64, out: &mut Vec<u8>) {
    let mut buffer = itoa::Buffer::new();
    out.extend_from_slice(buffer.format(x).as_bytes());
}
