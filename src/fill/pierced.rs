//! Pierced loops: holes whose own loop passes through mesh faces, and the faces their
//! patches may cross when they are filled anyway.

use crate::holes::Hole;
use crate::intersect::{segment_crossings, TriangleIndex};

/// The start of the reason of a hole left open because an edge of its own loop passes
/// through a mesh face (the loop runs through another part of the mesh, as the teapot's
/// handle end through its body): every patch contains that edge, so every patch would
/// intersect that face.
pub const LOOP_PASSES_THROUGH_MESH: &str = "the loop itself passes through the mesh";

/// A hole whose own loop passes through mesh faces ([`LOOP_PASSES_THROUGH_MESH`]).
pub(super) struct Pierced {
    /// Why it is left open (with [`FillOptions::fill_pierced_loops`] off).
    pub(super) reason: String,
    /// What its report says when it is filled anyway.
    pub(super) crossing: String,
    /// The faces its patches may intersect when it is filled anyway, in increasing order:
    /// every face of the other components that the loop passes through and the faces of
    /// its own component that the loop passes through.
    pub(super) crossable: Vec<u32>,
}

/// Whether an edge of `hole`'s loop passes through a mesh face, and if so what that allows
/// with `fill_pierced_loops` (`component_faces`: the faces of each component, in order).
pub(super) fn pierced_loop(
    index: &TriangleIndex<'_>,
    face_component: &[u32],
    component_faces: &[Vec<u32>],
    hole: &Hole,
    fill_pierced_loops: bool,
) -> Option<Pierced> {
    let n = hole.vertices.len();
    let mut crossed: Vec<(u32, u32, u32)> = Vec::new();
    for i in 0..n {
        let (a, b) = (hole.vertices[i], hole.vertices[(i + 1) % n]);
        crossed.extend(segment_crossings(index, a, b).into_iter().map(|f| (a, b, f)));
    }
    let &(a, b, f) = crossed.first()?;
    let part = |f: u32| face_component.get(f as usize).copied().filter(|&c| c != u32::MAX);
    let other = match part(f) {
        Some(c) if c as usize != hole.component => format!(" (another part, component {c})"),
        _ => String::new(),
    };
    let reason = format!(
        "{LOOP_PASSES_THROUGH_MESH}: its edge {a}–{b} crosses mesh face {f}{other}, so every patch would intersect that face"
    );
    let mut parts: Vec<u32> = crossed
        .iter()
        .filter_map(|&(_, _, f)| part(f))
        .filter(|&c| c as usize != hole.component)
        .collect();
    parts.sort_unstable();
    parts.dedup();
    let mut own: Vec<u32> = crossed
        .iter()
        .map(|&(_, _, f)| f)
        .filter(|&f| part(f).is_none_or(|c| c as usize == hole.component))
        .collect();
    own.sort_unstable();
    own.dedup();
    let mut allowed = Vec::new();
    if !parts.is_empty() {
        allowed.push(format!("the other part(s) {parts:?}"));
    }
    if !own.is_empty() {
        allowed.push(format!("{} face(s) of its own part that the loop passes through", own.len()));
    }
    let crossing = format!(
        "its loop passes through {} mesh face(s), the first at its edge {a}–{b}; its patch may cross {} (fill_pierced_loops)",
        crossed.len(),
        allowed.join(" and ")
    );
    let crossable = if fill_pierced_loops {
        let mut faces: Vec<u32> = parts
            .iter()
            .flat_map(|&c| component_faces[c as usize].iter().copied())
            .chain(own)
            .collect();
        faces.sort_unstable();
        faces
    } else {
        Vec::new()
    };
    Some(Pierced {
        reason,
        crossing,
        crossable,
    })
}
