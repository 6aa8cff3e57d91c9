//! PLY: `ascii`, `binary_little_endian` and `binary_big_endian`; faces as a `face` list
//! and/or `tristrips` (`-1` restarts a strip, odd triangles flip their first two corners,
//! degenerate strip triangles dropped).
//!
//! Every scalar property of `vertex` and `face` is kept with its type: `red/green/blue[/alpha]`
//! become `color`, `nx/ny/nz` `normal`, `s/t`, `u/v`, `texture_u/texture_v` `uv`, anything else
//! its own name; a face `texcoord` list (two values per corner) becomes corner texture
//! coordinates. Other elements and other lists are read past and dropped.

use super::column::{write_f64, write_int, Column, ScalarType};
use super::text::is_space;
use super::{fail, gather_rows, triangulate_fans, Attributes, MeshFile, Parsed, Property};
use crate::error::{Error, Result};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

#[derive(Debug)]
struct PropertyDef {
    name: String,
    ty: ScalarType,
    /// The type of the length of a list; `None` for a scalar.
    count: Option<ScalarType>,
}

#[derive(Debug)]
struct ElementDef {
    name: String,
    count: u64,
    props: Vec<PropertyDef>,
}

/// The canonical groups of vertex and face properties, each with its accepted name sets.
const GROUPS: [(&str, &[&[&str]]); 3] = [
    ("color", &[&["red", "green", "blue", "alpha"], &["diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha"]]),
    ("normal", &[&["nx", "ny", "nz"], &["normal_x", "normal_y", "normal_z"]]),
    ("uv", &[&["s", "t"], &["u", "v"], &["texture_u", "texture_v"], &["texture_s", "texture_t"]]),
];

fn plural(element: &str) -> String {
    match element {
        "vertex" => "vertices".into(),
        "face" => "faces".into(),
        other => format!("'{other}' records"),
    }
}

fn find_end_header(data: &[u8]) -> Option<usize> {
    let head = &data[..data.len().min(1 << 20)];
    let mut at = 0;
    while let Some(pos) = head[at..].windows(10).position(|w| w == b"end_header") {
        let start = at + pos;
        at = start + 10;
        if start > 0 && head[start - 1] != b'\n' {
            continue;
        }
        let mut end = at;
        while end < head.len() && (head[end] == b' ' || head[end] == b'\t') {
            end += 1;
        }
        if end < head.len() && head[end] == b'\r' {
            end += 1;
        }
        if end == head.len() && end == data.len() {
            return Some(end);
        }
        if end < head.len() && head[end] == b'\n' {
            return Some(end + 1);
        }
    }
    None
}

fn header(data: &[u8]) -> Result<(Encoding, Vec<ElementDef>, usize)> {
    if !(data.starts_with(b"ply\n") || data.starts_with(b"ply\r\n")) {
        return fail("not a PLY file (it does not start with 'ply')");
    }
    let Some(body) = find_end_header(data) else {
        return fail("PLY header has no 'end_header' line");
    };
    let Ok(text) = std::str::from_utf8(&data[..body]) else {
        return fail("PLY header is not ASCII text");
    };
    if !text.is_ascii() {
        return fail("PLY header is not ASCII text");
    }
    let mut encoding = None;
    let mut elements: Vec<ElementDef> = Vec::new();
    for (number, raw) in text.lines().enumerate().skip(1) {
        let number = number + 1;
        let words: Vec<&str> = raw.split_whitespace().collect();
        let Some(&key) = words.first() else { continue };
        let ty = |name: &str| {
            ScalarType::from_ply(name)
                .ok_or_else(|| Error::Parse(format!("unknown PLY type '{name}' at header line {number}")))
        };
        match key {
            "comment" | "obj_info" => {}
            "end_header" => break,
            "format" => {
                encoding = Some(match words.get(1) {
                    Some(&"ascii") => Encoding::Ascii,
                    Some(&"binary_little_endian") => Encoding::Little,
                    Some(&"binary_big_endian") => Encoding::Big,
                    _ => return fail(format!("unknown PLY format line '{}'", raw.trim())),
                })
            }
            "element" => {
                if words.len() != 3 {
                    return fail(format!("bad PLY element line '{}'", raw.trim()));
                }
                let Ok(count) = words[2].parse::<u64>() else {
                    return fail(format!("bad element count in '{}'", raw.trim()));
                };
                elements.push(ElementDef { name: words[1].to_string(), count, props: Vec::new() });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return fail(format!("PLY property before any element at header line {number}"));
                };
                let prop = if words.len() == 5 && words[1] == "list" {
                    PropertyDef { name: words[4].to_string(), ty: ty(words[3])?, count: Some(ty(words[2])?) }
                } else if words.len() == 3 {
                    PropertyDef { name: words[2].to_string(), ty: ty(words[1])?, count: None }
                } else {
                    return fail(format!("bad PLY property line '{}'", raw.trim()));
                };
                element.props.push(prop);
            }
            _ => {
                let shown: String = raw.trim().chars().take(40).collect();
                return fail(format!("unexpected PLY header line {number}: '{shown}'"));
            }
        }
    }
    let Some(encoding) = encoding else {
        return fail("PLY header has no 'format' line");
    };
    Ok((encoding, elements, body))
}

/// Where the values of one property go while the body is read.
#[derive(Clone, Copy)]
enum Sink {
    Skip,
    Position(usize),
    /// A kept scalar: index into the element's columns.
    Column(usize),
    /// The face or strip index list.
    Indices,
    /// The face `texcoord` list.
    Texcoords,
}

/// Sequential access to the body: binary bytes or ASCII tokens.
trait Body {
    /// The next value of type `ty`, or `None` at the end of the data.
    fn value(&mut self, ty: ScalarType) -> Result<Option<f64>>;
    /// Appends the next value to `column` (in the column's type), or `false` at the end.
    fn value_into(&mut self, column: &mut Column) -> Result<bool>;
    /// How many more values of the smallest size could follow (an upper bound).
    fn capacity_hint(&self) -> usize;
}

struct Binary<'a> {
    data: &'a [u8],
    pos: usize,
    big_endian: bool,
}

impl Body for Binary<'_> {
    #[inline]
    fn value(&mut self, ty: ScalarType) -> Result<Option<f64>> {
        let size = ty.size();
        if self.pos + size > self.data.len() {
            return Ok(None);
        }
        let v = ty.decode(&self.data[self.pos..], self.big_endian);
        self.pos += size;
        Ok(Some(v))
    }

    #[inline]
    fn value_into(&mut self, column: &mut Column) -> Result<bool> {
        let size = column.scalar_type().size();
        if self.pos + size > self.data.len() {
            return Ok(false);
        }
        column.push_bytes(&self.data[self.pos..], self.big_endian);
        self.pos += size;
        Ok(true)
    }

    fn capacity_hint(&self) -> usize {
        self.data.len() - self.pos
    }
}

struct Ascii<'a> {
    data: &'a [u8],
    pos: usize,
}

impl Ascii<'_> {
    #[inline]
    fn token(&mut self) -> Result<Option<f64>> {
        let d = self.data;
        let mut i = self.pos;
        while i < d.len() && is_space(d[i]) {
            i += 1;
        }
        if i == d.len() {
            self.pos = i;
            return Ok(None);
        }
        let start = i;
        while i < d.len() && !is_space(d[i]) {
            i += 1;
        }
        self.pos = i;
        let token = &d[start..i];
        match super::text::parse_f64(token) {
            Some(v) => Ok(Some(v)),
            None => {
                let shown: String = String::from_utf8_lossy(token).chars().take(30).collect();
                fail(format!("ASCII PLY body contains a non-number '{shown}'"))
            }
        }
    }
}

impl Body for Ascii<'_> {
    #[inline]
    fn value(&mut self, _ty: ScalarType) -> Result<Option<f64>> {
        self.token()
    }

    #[inline]
    fn value_into(&mut self, column: &mut Column) -> Result<bool> {
        Ok(match self.token()? {
            Some(v) => {
                column.push(v);
                true
            }
            None => false,
        })
    }

    fn capacity_hint(&self) -> usize {
        (self.data.len() - self.pos) / 2 + 1
    }
}

/// What one element's body gave.
#[derive(Default)]
struct ElementValues {
    positions: Vec<[f64; 3]>,
    columns: Vec<Column>,
    /// Index list values, one after another, and the length of each record's list.
    indices: Vec<i64>,
    lengths: Vec<u32>,
    /// Texcoord list values and their lengths.
    texcoords: Vec<f64>,
    texcoord_lengths: Vec<u32>,
}

fn read_element<B: Body>(body: &mut B, element: &ElementDef, sinks: &[Sink], encoding: Encoding) -> Result<ElementValues> {
    let n = element.count;
    let truncated = |got: u64| Error::Parse(format!("file is truncated (expected {n} {}, got {got})", plural(&element.name)));
    if element.props.is_empty() {
        // records without properties hold nothing (reading 2^64 of them would never end)
        return Ok(ElementValues::default());
    }
    // records of fixed size: the count must fit the bytes left, before anything is allocated
    let min_record: usize = element
        .props
        .iter()
        .map(|p| match (encoding, p.count) {
            (Encoding::Ascii, _) => 1,
            (_, Some(c)) => c.size(),
            (_, None) => p.ty.size(),
        })
        .sum();
    let fixed = element.props.iter().all(|p| p.count.is_none());
    let room = body.capacity_hint().checked_div(min_record).map_or(u64::MAX, |r| r as u64);
    if fixed && encoding != Encoding::Ascii && room < n {
        return Err(truncated(room));
    }
    let rows = n.min(room) as usize;
    let mut out = ElementValues::default();
    let mut kept_types = Vec::new();
    for (p, sink) in element.props.iter().zip(sinks) {
        match sink {
            Sink::Position(_) if out.positions.capacity() == 0 => out.positions.reserve(rows),
            Sink::Column(_) => kept_types.push(p.ty),
            Sink::Indices => {
                out.lengths.reserve(rows);
                out.indices.reserve(rows.saturating_mul(3).min(body.capacity_hint()));
            }
            _ => {}
        }
    }
    out.columns = kept_types.into_iter().map(|t| Column::with_capacity(t, rows)).collect();
    let mut position = [0.0f64; 3];
    let has_position = sinks.iter().any(|s| matches!(s, Sink::Position(_)));
    for r in 0..n {
        for (p, &sink) in element.props.iter().zip(sinks) {
            match p.count {
                None => match sink {
                    Sink::Column(c) => {
                        if !body.value_into(&mut out.columns[c])? {
                            return Err(truncated(r));
                        }
                    }
                    _ => {
                        let Some(v) = body.value(p.ty)? else { return Err(truncated(r)) };
                        if let Sink::Position(k) = sink {
                            position[k] = v;
                        }
                    }
                },
                Some(count_type) => {
                    let Some(k) = body.value(count_type)? else { return Err(truncated(r)) };
                    if k < 0.0 {
                        return fail(format!("{} {r} has a negative list length {k}", element.name));
                    }
                    if k != k.trunc() || k > u32::MAX as f64 {
                        return fail(format!("{} {r} has a bad list length {k}", element.name));
                    }
                    let k = k as usize;
                    if k > body.capacity_hint().saturating_mul(8) {
                        return Err(truncated(r));
                    }
                    match sink {
                        Sink::Indices => {
                            out.lengths.push(k as u32);
                            for _ in 0..k {
                                let Some(v) = body.value(p.ty)? else { return Err(truncated(r)) };
                                if v != v.trunc() {
                                    let label = if element.name == "face" { "face" } else { "triangle strip" };
                                    return fail(format!("{label} indices must be integers"));
                                }
                                out.indices.push(v as i64);
                            }
                        }
                        Sink::Texcoords => {
                            out.texcoord_lengths.push(k as u32);
                            for _ in 0..k {
                                let Some(v) = body.value(p.ty)? else { return Err(truncated(r)) };
                                out.texcoords.push(v);
                            }
                        }
                        _ => {
                            for _ in 0..k {
                                if body.value(p.ty)?.is_none() {
                                    return Err(truncated(r));
                                }
                            }
                        }
                    }
                }
            }
        }
        if has_position {
            out.positions.push(position);
        }
    }
    Ok(out)
}

/// The sinks of an element's properties and the kept scalar properties in column order.
fn plan(element: &ElementDef, role: &str) -> (Vec<Sink>, Vec<String>) {
    let mut sinks = Vec::with_capacity(element.props.len());
    let mut kept = Vec::new();
    let mut have_indices = false;
    for p in &element.props {
        let sink = match (role, p.count, p.name.as_str()) {
            ("vertex", None, "x") => Sink::Position(0),
            ("vertex", None, "y") => Sink::Position(1),
            ("vertex", None, "z") => Sink::Position(2),
            ("face" | "tristrips", Some(_), "vertex_indices" | "vertex_index") if !have_indices => {
                have_indices = true;
                Sink::Indices
            }
            ("face", Some(_), "texcoord") => Sink::Texcoords,
            ("vertex" | "face", None, name) => {
                kept.push(name.to_string());
                Sink::Column(kept.len() - 1)
            }
            _ => Sink::Skip,
        };
        sinks.push(sink);
    }
    (sinks, kept)
}

/// Groups the kept scalar columns into canonical properties (see [`GROUPS`]).
fn group(names: Vec<String>, columns: Vec<Column>) -> Vec<Property> {
    let mut slots: Vec<Option<Column>> = columns.into_iter().map(Some).collect();
    let mut out: Vec<(usize, Property)> = Vec::new();
    for (key, alternatives) in GROUPS {
        for set in alternatives {
            // the first three (or two) names are required, a fourth (alpha) is optional
            let required = if set.len() == 4 { 3 } else { set.len() };
            let at: Vec<Option<usize>> = set.iter().map(|s| names.iter().position(|n| n == s)).collect();
            if at[..required].iter().any(|a| a.is_none()) || at.iter().flatten().any(|&i| slots[i].is_none()) {
                continue;
            }
            let members: Vec<usize> = at.into_iter().flatten().collect();
            let parts: Vec<Column> = members.iter().map(|&i| slots[i].take().unwrap()).collect();
            let ty = parts[0].scalar_type();
            let ty = if parts.iter().all(|c| c.scalar_type() == ty) { ty } else { ScalarType::F64 };
            let rows = parts[0].len();
            let mut values = Column::with_capacity(ty, rows * parts.len());
            for r in 0..rows {
                for c in &parts {
                    values.push(c.get(r));
                }
            }
            let names = members.iter().map(|&i| names[i].clone()).collect();
            out.push((members[0], Property { key: key.to_string(), names, values }));
            break;
        }
    }
    for (i, slot) in slots.into_iter().enumerate() {
        if let Some(values) = slot {
            out.push((i, Property { key: names[i].clone(), names: vec![names[i].clone()], values }));
        }
    }
    out.sort_by_key(|(i, _)| *i);
    out.into_iter().map(|(_, p)| p).collect()
}

/// Checks list indices against `0..vertices` (and `-1` where `restart`), naming the record.
fn check_indices(values: &[i64], lengths: &[u32], vertices: usize, label: &str, restart: bool) -> Result<()> {
    let mut record = 0usize;
    let mut left = lengths.first().copied().unwrap_or(0);
    for &v in values {
        while left == 0 {
            record += 1;
            left = lengths[record];
        }
        left -= 1;
        if restart && v < -1 {
            return fail(format!("{label} {record} has an invalid index {v} (only -1 restarts)"));
        }
        if !restart && v < 0 {
            return fail(format!("{label} {record} has a negative vertex index {v}"));
        }
        if v >= vertices as i64 {
            return fail(format!("{label} {record} uses vertex index {v}, but there are only {vertices} vertices"));
        }
    }
    Ok(())
}

/// Decodes triangle strips: triangle `i` of a run is `(s[i], s[i+1], s[i+2])`, its first two
/// corners swapped for odd `i`; `-1` ends a run; triangles with two equal corners are dropped.
fn decode_strips(flat: &[i64], lengths: &[u32], triangles: &mut Vec<[u32; 3]>) {
    let mut start = 0usize;
    for &k in lengths {
        let strip = &flat[start..start + k as usize];
        for run in strip.split(|&v| v < 0) {
            for i in 0..run.len().saturating_sub(2) {
                let (a, b, c) = (run[i] as u32, run[i + 1] as u32, run[i + 2] as u32);
                if a == b || b == c || a == c {
                    continue;
                }
                triangles.push(if i % 2 == 1 { [b, a, c] } else { [a, b, c] });
            }
        }
        start += k as usize;
    }
}

/// The values of an element and the names of its kept scalar properties.
type Element = (ElementValues, Vec<String>);

/// Reads every element of the body; returns the first `vertex`, `face` and `tristrips`.
fn read_elements<B: Body>(
    body: &mut B,
    elements: &[ElementDef],
    encoding: Encoding,
) -> Result<(Option<Element>, Option<Element>, Option<ElementValues>)> {
    let mut seen: Vec<&str> = Vec::new();
    let (mut vertices, mut faces, mut strips) = (None, None, None);
    for element in elements {
        let first = !seen.contains(&element.name.as_str());
        seen.push(&element.name);
        let role = if first { element.name.as_str() } else { "" };
        let (sinks, kept) = plan(element, role);
        let values = read_element(body, element, &sinks, encoding)?;
        match role {
            "vertex" => vertices = Some((values, kept)),
            "face" => faces = Some((values, kept)),
            "tristrips" => strips = Some(values),
            _ => {}
        }
    }
    Ok((vertices, faces, strips))
}

pub(crate) fn read(data: &[u8]) -> Result<Parsed> {
    let (encoding, elements, body_start) = header(data)?;
    let Some(vertex) = elements.iter().find(|e| e.name == "vertex") else {
        return fail("PLY file has no 'vertex' element");
    };
    let missing: Vec<&str> =
        ["x", "y", "z"].into_iter().filter(|c| !vertex.props.iter().any(|p| p.count.is_none() && p.name == *c)).collect();
    if !missing.is_empty() {
        return fail(format!("PLY vertex element has no {} property", missing.join("/")));
    }
    for kind in ["face", "tristrips"] {
        if let Some(e) = elements.iter().find(|e| e.name == kind) {
            if !e.props.iter().any(|p| p.count.is_some() && (p.name == "vertex_indices" || p.name == "vertex_index")) {
                return fail(format!("PLY '{kind}' element has no vertex_indices list"));
            }
        }
    }
    let (vertices, faces, strips) = match encoding {
        Encoding::Ascii => read_elements(&mut Ascii { data, pos: body_start }, &elements, encoding)?,
        Encoding::Little | Encoding::Big => {
            let mut body = Binary { data, pos: body_start, big_endian: encoding == Encoding::Big };
            read_elements(&mut body, &elements, encoding)?
        }
    };
    let (vertex_values, vertex_names) = vertices.expect("the vertex element was checked above");
    let nv = vertex_values.positions.len();
    let mut attributes = Attributes { vertex: group(vertex_names, vertex_values.columns), ..Attributes::default() };
    let mut triangles = Vec::new();
    if let Some((values, names)) = faces {
        check_indices(&values.indices, &values.lengths, nv, "face", false)?;
        if names.is_empty() && values.texcoord_lengths.is_empty() && values.lengths.iter().all(|&k| k == 3) {
            // triangles only, nothing carried per face: the indices are the triangles (what
            // the fans below give, without their copies)
            triangles = values.indices.chunks_exact(3).map(|c| [c[0] as u32, c[1] as u32, c[2] as u32]).collect();
        } else {
            let flat: Vec<u32> = values.indices.iter().map(|&v| v as u32).collect();
            let corner_data = !values.texcoord_lengths.is_empty()
                && values.texcoord_lengths.iter().zip(&values.lengths).all(|(t, k)| *t == 2 * k);
            let mut source = Vec::new();
            let mut corners = Vec::new();
            let keep_source = !names.is_empty();
            let (source_out, corners_out) = (keep_source.then_some(&mut source), corner_data.then_some(&mut corners));
            triangulate_fans(&flat, &values.lengths, "face", &mut triangles, source_out, corners_out)?;
            attributes.face = gather_rows(group(names, values.columns), &source);
            if corner_data {
                attributes.texcoords = values.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
                attributes.corner_texcoords = corners.iter().map(|c| c.map(|i| i as i64)).collect();
            }
        }
    }
    if let Some(values) = strips {
        check_indices(&values.indices, &values.lengths, nv, "triangle strip", true)?;
        let before = triangles.len();
        decode_strips(&values.indices, &values.lengths, &mut triangles);
        // strip triangles carry no face values: zeros, and no corner texture coordinates
        let added = triangles.len() - before;
        for p in &mut attributes.face {
            let width = p.width();
            p.values.pad(added * width);
        }
        if !attributes.corner_texcoords.is_empty() {
            attributes.corner_texcoords.resize(triangles.len(), [-1; 3]);
        }
    }
    Ok(Parsed { positions: vertex_values.positions, triangles, attributes })
}

/// The PLY type that holds every value of `values` texture coordinates: float where that is
/// exact, else double.
fn texcoord_type(values: &[[f64; 2]]) -> ScalarType {
    if values.iter().flatten().all(|&v| (v as f32) as f64 == v) { ScalarType::F32 } else { ScalarType::F64 }
}

pub(crate) fn write(file: &MeshFile, ascii: bool) -> Vec<u8> {
    let mesh = &file.mesh;
    let a = &file.attributes;
    let n = mesh.positions.len();
    let index_type = if n <= i32::MAX as usize { ScalarType::I32 } else { ScalarType::U32 };
    let corners = !a.corner_texcoords.is_empty();
    let texcoord = texcoord_type(&a.texcoords);
    let mut out = Vec::with_capacity(n * 24 + mesh.triangles.len() * 13 + 512);
    let format = if ascii { "ascii" } else { "binary_little_endian" };
    let mut head = format!("ply\nformat {format} 1.0\ncomment written by holefill\nelement vertex {n}\n");
    head.push_str("property double x\nproperty double y\nproperty double z\n");
    for p in &a.vertex {
        for name in &p.names {
            head.push_str(&format!("property {} {name}\n", p.values.scalar_type().ply_name()));
        }
    }
    head.push_str(&format!("element face {}\nproperty list uchar {} vertex_indices\n", mesh.triangles.len(), index_type.ply_name()));
    for p in &a.face {
        for name in &p.names {
            head.push_str(&format!("property {} {name}\n", p.values.scalar_type().ply_name()));
        }
    }
    if corners {
        head.push_str(&format!("property list uchar {} texcoord\n", texcoord.ply_name()));
    }
    head.push_str("end_header\n");
    out.extend_from_slice(head.as_bytes());
    let corner_uv = |f: usize, k: usize| -> [f64; 2] {
        let t = a.corner_texcoords[f][k];
        if t >= 0 { a.texcoords[t as usize] } else { [0.0, 0.0] }
    };
    if ascii {
        for (i, p) in mesh.positions.iter().enumerate() {
            write_f64(p[0], &mut out);
            for c in &p[1..] {
                out.push(b' ');
                write_f64(*c, &mut out);
            }
            for prop in &a.vertex {
                let w = prop.width();
                for k in 0..w {
                    out.push(b' ');
                    prop.values.write_text(i * w + k, &mut out);
                }
            }
            out.push(b'\n');
        }
        for (f, t) in mesh.triangles.iter().enumerate() {
            out.push(b'3');
            for &v in t {
                out.push(b' ');
                write_int(v as i64, &mut out);
            }
            for prop in &a.face {
                let w = prop.width();
                for k in 0..w {
                    out.push(b' ');
                    prop.values.write_text(f * w + k, &mut out);
                }
            }
            if corners {
                out.extend_from_slice(b" 6");
                for k in 0..3 {
                    for value in corner_uv(f, k) {
                        out.push(b' ');
                        match texcoord {
                            ScalarType::F32 => super::column::write_f32(value as f32, &mut out),
                            _ => write_f64(value, &mut out),
                        }
                    }
                }
            }
            out.push(b'\n');
        }
        return out;
    }
    let plain = a.vertex.is_empty();
    if plain {
        for p in &mesh.positions {
            for c in p {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
    } else {
        for (i, p) in mesh.positions.iter().enumerate() {
            for c in p {
                out.extend_from_slice(&c.to_le_bytes());
            }
            for prop in &a.vertex {
                let w = prop.width();
                for k in 0..w {
                    prop.values.write_le(i * w + k, &mut out);
                }
            }
        }
    }
    for (f, t) in mesh.triangles.iter().enumerate() {
        out.push(3);
        for &v in t {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for prop in &a.face {
            let w = prop.width();
            for k in 0..w {
                prop.values.write_le(f * w + k, &mut out);
            }
        }
        if corners {
            out.push(6);
            for k in 0..3 {
                for value in corner_uv(f, k) {
                    match texcoord {
                        ScalarType::F32 => out.extend_from_slice(&(value as f32).to_le_bytes()),
                        _ => out.extend_from_slice(&value.to_le_bytes()),
                    }
                }
            }
        }
    }
    out
}
