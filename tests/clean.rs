//! Integration tests of the cleaning stage: crafted defects, random triangle soups and
//! the shared real models.

use std::path::PathBuf;

use holefill::{clean, CleanOptions, CleanReport, Error, HalfEdgeMesh, Mesh, NonManifoldPolicy};
use proptest::prelude::*;

fn mesh(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Mesh {
    Mesh::new(positions.to_vec(), triangles.to_vec()).expect("valid test mesh")
}

fn run(m: &Mesh, options: &CleanOptions) -> (Mesh, CleanReport) {
    clean(m, options).expect("clean succeeds")
}

/// The result is a manifold, consistently oriented surface: the half-edge builder accepts
/// it without splitting anything, and its structure is sound.
fn assert_manifold(m: &Mesh) -> HalfEdgeMesh {
    let he = HalfEdgeMesh::build(m, NonManifoldPolicy::Reject).expect("cleaned mesh is manifold");
    he.check_invariants().expect("half-edge invariants hold");
    assert!(directed_edges_unique(m), "some directed edge is used twice");
    he
}

/// No directed edge is traversed by two faces: every shared edge is run in opposite
/// directions (a consistent orientation) and no edge has more than two faces' worth of
/// the same direction.
fn directed_edges_unique(m: &Mesh) -> bool {
    let mut edges: Vec<(u32, u32)> = m
        .triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .collect();
    let n = edges.len();
    edges.sort_unstable();
    edges.dedup();
    edges.len() == n
}

fn signed_volume(m: &Mesh) -> f64 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| glam::DVec3::from_array(m.positions[v as usize]));
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

fn flipped(t: [u32; 3]) -> [u32; 3] {
    [t[0], t[2], t[1]]
}

/// The same triangle up to rotation of its corners.
fn same_oriented(a: [u32; 3], b: [u32; 3]) -> bool {
    (0..3).any(|r| (0..3).all(|k| a[k] == b[(k + r) % 3]))
}

const SQUARE: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [1.0, 1.0, 0.0],
];

fn tetrahedron() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let p = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    // outward normals
    let t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    (p, t)
}

/// A hexagonal fan of six triangles around vertex 0 in the plane z = 0, counter-clockwise.
fn hexagon() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut p = vec![[0.0, 0.0, 0.0]];
    for i in 0..6 {
        let a = std::f64::consts::PI / 3.0 * i as f64;
        p.push([a.cos(), a.sin(), 0.0]);
    }
    let t = (0..6u32).map(|i| [0, 1 + i, 1 + (i + 1) % 6]).collect();
    (p, t)
}

/// A Möbius band of `n` quads (two triangles each), consistently oriented everywhere
/// except where it closes with a half twist.
fn mobius(n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    for i in 0..n {
        let theta = std::f64::consts::TAU * i as f64 / n as f64;
        let (radial, up) = ((theta / 2.0).cos() * 0.3, (theta / 2.0).sin() * 0.3);
        for s in [1.0, -1.0] {
            let r = 1.0 + s * radial;
            p.push([r * theta.cos(), r * theta.sin(), s * up]);
        }
    }
    let (a, b) = (|i: usize| 2 * i as u32, |i: usize| 2 * i as u32 + 1);
    let mut t = Vec::new();
    for i in 0..n {
        // after a full turn the + side of the band is the - side
        let (an, bn) = if i + 1 < n {
            (a(i + 1), b(i + 1))
        } else {
            (b(0), a(0))
        };
        t.push([a(i), b(i), bn]);
        t.push([a(i), bn, an]);
    }
    (p, t)
}

#[test]
fn flipped_neighbour_is_fixed() {
    let m = mesh(&SQUARE, &[[0, 1, 2], [1, 2, 3]]);
    assert!(
        HalfEdgeMesh::build(&m, NonManifoldPolicy::Reject).is_err(),
        "input is inconsistent"
    );
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.faces_flipped, 1);
    assert_eq!(out.triangles.len(), 2);
    // a tie keeps the first face's orientation
    assert!(same_oriented(out.triangles[0], [0, 1, 2]));
    assert!(same_oriented(out.triangles[1], [2, 1, 3]));
    let he = assert_manifold(&out);
    assert_eq!(he.boundary_loops().len(), 1);
}

#[test]
fn open_component_follows_its_majority() {
    // the first two faces of six are flipped; the search starts at the first, so the
    // majority rule has to turn its result around
    let (p, t) = hexagon();
    let mut m = t.clone();
    m[0] = flipped(m[0]);
    m[1] = flipped(m[1]);
    let (out, report) = run(&mesh(&p, &m), &CleanOptions::default());
    assert_eq!(report.faces_flipped, 2);
    for (a, b) in out.triangles.iter().zip(&t) {
        assert!(same_oriented(*a, *b));
    }
    assert_manifold(&out);
}

#[test]
fn inward_tetrahedron_is_turned_outward() {
    let (p, t) = tetrahedron();
    let inward: Vec<[u32; 3]> = t.iter().map(|&t| flipped(t)).collect();
    let m = mesh(&p, &inward);
    assert!(signed_volume(&m) < 0.0);
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.faces_flipped, 4);
    assert!((signed_volume(&out) - 1.0 / 6.0).abs() < 1e-12);
    let he = assert_manifold(&out);
    assert!(he.boundary_loops().is_empty());

    // three of four faces inward: the majority would keep them, the volume rule does not
    let mut mixed = inward.clone();
    mixed[0] = t[0];
    let (out, report) = run(&mesh(&p, &mixed), &CleanOptions::default());
    assert_eq!(report.faces_flipped, 3);
    assert!(signed_volume(&out) > 0.0);
    assert_manifold(&out);

    // an outward one is left alone
    let (out, report) = run(&mesh(&p, &t), &CleanOptions::default());
    assert_eq!(report.faces_flipped, 0);
    assert_eq!(out, mesh(&p, &t));
}

#[test]
fn fin_on_an_edge_is_removed() {
    // a fin (apex 7) stands on the spoke 0-1 of a hexagonal fan; it comes first and runs
    // 0-1 the same way as the fan's last face, so neither face order nor orientation
    // favours the fan: only the size of the fin's piece says that the fin must go
    let (mut p, mut t) = hexagon();
    p.push([0.5, 0.0, 1.0]);
    t.insert(0, [1, 0, 7]);
    let m = mesh(&p, &t);
    assert!(HalfEdgeMesh::build(&m, NonManifoldPolicy::Reject).is_err());
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.illegal_edges, 1);
    assert_eq!(report.faces_removed_for_illegal_edges, 1);
    assert_eq!(report.components, 1);
    assert_eq!(report.manifold_components, 2);
    assert_eq!(out.triangles.len(), 6);
    assert_eq!(out.positions.len(), 7, "the fin's apex is dropped");
    assert!(out.triangles.iter().all(|t| t.iter().all(|&v| v < 7)));
    assert_manifold(&out);
}

#[test]
fn three_faces_on_one_edge_keep_an_opposite_pair() {
    // three lone triangles on the edge 0-1: two run it 0->1, one 1->0
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let t = [[0, 1, 2], [0, 1, 3], [1, 0, 4]];
    let (out, report) = run(&mesh(&p, &t), &CleanOptions::default());
    assert_eq!(
        (report.illegal_edges, report.faces_removed_for_illegal_edges),
        (1, 1)
    );
    assert_eq!(out.triangles.len(), 2);
    assert_eq!(
        report.faces_flipped, 0,
        "the pair kept already runs the edge both ways"
    );
    assert_manifold(&out);
}

#[test]
fn face_on_two_illegal_edges_goes_first() {
    // edges 0-1 and 0-2 have three faces each; face 2 sits on both
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.5, -1.0, 0.0],
        [-1.0, 0.5, 0.0],
        [0.3, 0.3, 1.0],
        [0.6, 0.0, 1.0],
        [0.0, 0.6, -1.0],
    ];
    let t = [[0, 3, 1], [2, 4, 0], [0, 1, 2], [1, 0, 6], [0, 2, 7]];
    let (out, report) = run(&mesh(&p, &t), &CleanOptions::default());
    assert_eq!(report.illegal_edges, 2);
    assert_eq!(report.faces_removed_for_illegal_edges, 1);
    assert!(!out
        .triangles
        .iter()
        .any(|t| same_oriented(*t, [0, 1, 2]) || same_oriented(*t, [0, 2, 1])));
    assert_manifold(&out);
}

#[test]
fn bow_tie_vertex_is_split() {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 0.0, 0.0],
        [-1.0, -1.0, 0.0],
    ];
    let m = mesh(&p, &[[0, 1, 2], [0, 3, 4]]);
    assert!(HalfEdgeMesh::build(&m, NonManifoldPolicy::Reject).is_err());
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.components, 2);
    assert_eq!(report.nonmanifold_vertices_split, 1);
    assert_eq!(report.vertices_added_by_split, 1);
    assert_eq!(out.positions.len(), 6);
    assert_eq!(
        out.positions[5], p[0],
        "the copy has the pinch vertex's position"
    );
    assert_eq!(out.triangles, vec![[0, 1, 2], [5, 3, 4]]);
    let he = assert_manifold(&out);
    assert_eq!(he.boundary_loops().len(), 2);
}

#[test]
fn duplicate_and_degenerate_faces_are_removed() {
    let t = [
        [0, 1, 2],
        [2, 0, 1],
        [0, 2, 1],
        [0, 0, 1],
        [1, 3, 3],
        [2, 1, 3],
        [3, 1, 2],
    ];
    let (out, report) = run(&mesh(&SQUARE, &t), &CleanOptions::default());
    assert_eq!(report.degenerate_faces_removed, 2);
    assert_eq!(report.duplicate_faces_removed, 3);
    assert_eq!(
        out.triangles,
        vec![[0, 1, 2], [2, 1, 3]],
        "the first of each set stays"
    );
    assert_manifold(&out);
}

#[test]
fn identical_positions_are_welded() {
    // the second triangle has its own copies of the shared corners; one copy is -0.0
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0, -0.0, 0.0],
        [-0.0, 1.0, -0.0],
    ];
    let m = mesh(&p, &[[0, 1, 2], [5, 4, 3]]);
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.vertices_welded, 2);
    assert_eq!(report.unreferenced_vertices_removed, 2);
    assert_eq!(out.positions, SQUARE.to_vec());
    assert_eq!(out.triangles, vec![[0, 1, 2], [2, 1, 3]]);
    let he = assert_manifold(&out);
    assert_eq!(he.boundary_loops().len(), 1);

    // without welding the two triangles stay apart
    let (out, report) = run(
        &m,
        &CleanOptions {
            weld_tolerance: None,
            ..CleanOptions::default()
        },
    );
    assert_eq!((report.vertices_welded, report.components), (0, 2));
    assert_eq!(out.positions.len(), 6);
}

#[test]
fn non_destructive_welds_seams_but_never_joins_surfaces_at_a_point() {
    // triangles 0 and 1 share an edge through copies of two corners (a seam); triangle 2
    // touches triangle 0 only at a copy of corner 0 (a pinch, as splitting one leaves it)
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
    ];
    let m = mesh(&p, &[[0, 1, 2], [5, 4, 3], [6, 7, 8]]);
    let (out, report) = run(&m, &CleanOptions::non_destructive());
    assert_eq!(report.vertices_welded, 2, "the seam's two copies weld, the pinch's does not");
    assert_eq!(out.triangles, vec![[0, 1, 2], [2, 1, 3], [6, 7, 8]]);
    let he = HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject);
    assert!(he.is_ok(), "no pinch vertex made: {:?}", he.err());
    // welding by position alone joins the pinch too
    let by_position = CleanOptions {
        weld_only_joining_edges: false,
        ..CleanOptions::non_destructive()
    };
    let (out, report) = run(&m, &by_position);
    assert_eq!(report.vertices_welded, 3);
    assert_eq!(out.triangles[2], [0, 7, 8]);
}

#[test]
fn near_positions_weld_within_the_tolerance() {
    let e = 1e-7;
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0 + e, -e, 0.0],
        [0.0, 1.0 - e, e],
    ];
    let m = mesh(&p, &[[0, 1, 2], [5, 4, 3]]);
    let exact = run(&m, &CleanOptions::default()).1;
    assert_eq!((exact.vertices_welded, exact.components), (0, 2));
    let (out, report) = run(
        &m,
        &CleanOptions {
            weld_tolerance: Some(1e-6),
            ..CleanOptions::default()
        },
    );
    assert_eq!((report.vertices_welded, report.components), (2, 1));
    assert_eq!(
        out.positions,
        SQUARE.to_vec(),
        "each group keeps its first vertex's position"
    );
    assert_manifold(&out);
    let too_small = run(
        &m,
        &CleanOptions {
            weld_tolerance: Some(1e-8),
            ..CleanOptions::default()
        },
    )
    .1;
    assert_eq!(too_small.vertices_welded, 0);

    // chains weld: 0 - 0.9 t - 1.8 t are one group although the ends are 1.8 t apart
    let chain = [
        [0.0, 0.0, 0.0],
        [0.9, 0.0, 0.0],
        [1.8, 0.0, 0.0],
        [5.0, 0.0, 0.0],
        [5.0, 5.0, 0.0],
    ];
    let m = mesh(&chain, &[[0, 3, 4], [1, 3, 4], [2, 3, 4]]);
    let (out, report) = run(
        &m,
        &CleanOptions {
            weld_tolerance: Some(1.0),
            ..CleanOptions::default()
        },
    );
    assert_eq!(report.vertices_welded, 2);
    assert_eq!(report.duplicate_faces_removed, 2);
    assert_eq!(out.triangles.len(), 1);
}

#[test]
fn welding_everything_leaves_no_faces() {
    let m = mesh(&SQUARE, &[[0, 1, 2], [2, 1, 3]]);
    let result = clean(
        &m,
        &CleanOptions {
            weld_tolerance: Some(10.0),
            ..CleanOptions::default()
        },
    );
    assert!(matches!(result, Err(Error::NoFaces { .. })), "{result:?}");
}

#[test]
fn small_components_are_removed_by_area_ratio() {
    // a unit square (area 1) and a far triangle of area 0.005
    let mut p = SQUARE.to_vec();
    p.extend([[5.0, 5.0, 5.0], [5.1, 5.0, 5.0], [5.0, 5.1, 5.0]]);
    let m = mesh(&p, &[[0, 1, 2], [2, 1, 3], [4, 5, 6]]);
    let with = |ratio| CleanOptions {
        min_component_area_ratio: ratio,
        ..CleanOptions::default()
    };

    let (out, report) = run(&m, &with(Some(0.01)));
    assert_eq!(
        (
            report.components,
            report.components_removed,
            report.faces_removed_small_components
        ),
        (2, 1, 1)
    );
    assert_eq!(out.triangles, vec![[0, 1, 2], [2, 1, 3]]);
    assert_eq!(out.positions.len(), 4);

    for ratio in [None, Some(0.001), Some(0.0)] {
        let (out, report) = run(&m, &with(ratio));
        assert_eq!(
            (report.components_removed, out.triangles.len()),
            (0, 3),
            "{ratio:?}"
        );
    }
    // ratio 1 keeps only the largest, never everything
    let (out, _) = run(&m, &with(Some(1.0)));
    assert_eq!(out.triangles.len(), 2);
}

#[test]
fn mobius_band_is_cut_only_when_asked() {
    let (p, t) = mobius(12);
    let m = mesh(&p, &t);
    let (out, report) = run(&m, &CleanOptions::default());
    assert_eq!(report.non_orientable_edges, 1);
    assert_eq!(report.faces_removed_non_orientable, 1);
    assert_eq!(out.triangles.len(), t.len() - 1);
    assert_manifold(&out);

    let keep = CleanOptions {
        remove_non_orientable: false,
        ..CleanOptions::default()
    };
    let (out, report) = run(&m, &keep);
    assert_eq!(report.non_orientable_edges, 1);
    assert_eq!(report.faces_removed_non_orientable, 0);
    assert_eq!(out.triangles.len(), t.len());
    assert!(
        HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject).is_err(),
        "a Möbius band has no orientation"
    );

    let (out, report) = run(&m, &CleanOptions::non_destructive());
    assert_eq!(
        (report.non_orientable_edges, out.triangles.len()),
        (1, t.len())
    );
}

#[test]
fn non_destructive_keeps_every_proper_face_and_vertex() {
    let (hp, ht) = hexagon();
    let mut fin = (hp.clone(), ht.clone());
    fin.0.push([0.5, 0.0, 1.0]);
    fin.1.push([1, 0, 7]);
    let bow_tie = (
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [-1.0, -1.0, 0.0],
        ],
        vec![[0, 1, 2], [0, 3, 4]],
    );
    let mut small = (
        SQUARE.to_vec(),
        vec![[0, 1, 2], [1, 2, 3], [2, 1, 3], [3, 3, 1]],
    );
    small.0.extend([
        [5.0, 5.0, 5.0],
        [5.1, 5.0, 5.0],
        [5.0, 5.1, 5.0],
        [9.0, 9.0, 9.0],
    ]);
    small.1.push([4, 5, 6]);
    for (p, t) in [fin, bow_tie, mobius(8), small] {
        let m = mesh(&p, &t);
        let (out, report) = run(&m, &CleanOptions::non_destructive());
        assert_eq!(
            out.triangles.len(),
            t.len() - report.degenerate_faces_removed - report.duplicate_faces_removed
        );
        assert_eq!(out.positions, p, "no vertex is dropped, moved or added");
    }
}

#[test]
fn invalid_options_are_refused() {
    let m = mesh(&SQUARE, &[[0, 1, 2]]);
    for options in [
        CleanOptions {
            weld_tolerance: Some(-1e-9),
            ..CleanOptions::default()
        },
        CleanOptions {
            weld_tolerance: Some(f64::NAN),
            ..CleanOptions::default()
        },
        CleanOptions {
            weld_tolerance: Some(f64::INFINITY),
            ..CleanOptions::default()
        },
        CleanOptions {
            min_component_area_ratio: Some(1.5),
            ..CleanOptions::default()
        },
        CleanOptions {
            min_component_area_ratio: Some(-0.1),
            ..CleanOptions::default()
        },
        CleanOptions {
            min_component_area_ratio: Some(f64::NAN),
            ..CleanOptions::default()
        },
    ] {
        assert!(
            matches!(options.validate(), Err(Error::InvalidOption { .. })),
            "{options:?}"
        );
        assert!(
            matches!(clean(&m, &options), Err(Error::InvalidOption { .. })),
            "{options:?}"
        );
    }
    assert!(CleanOptions::default().validate().is_ok());
    assert!(CleanOptions::non_destructive().validate().is_ok());
}

#[test]
fn default_and_non_destructive_presets() {
    let d = CleanOptions::default();
    assert_eq!(d.weld_tolerance, Some(0.0));
    assert_eq!(d.min_component_area_ratio, None);
    assert!(d.remove_degenerate_faces && d.remove_duplicate_faces && d.resolve_illegal_edges);
    assert!(d.fix_orientation && d.remove_non_orientable);
    assert!(d.split_nonmanifold_vertices && d.remove_unreferenced_vertices);
    let n = CleanOptions::non_destructive();
    assert_eq!(n.weld_tolerance, Some(0.0));
    assert!(n.remove_degenerate_faces && n.remove_duplicate_faces && n.fix_orientation);
    assert!(
        !n.resolve_illegal_edges
            && !n.remove_non_orientable
            && n.min_component_area_ratio.is_none()
    );
    assert!(!n.split_nonmanifold_vertices && !n.remove_unreferenced_vertices);
}

fn soup() -> impl Strategy<Value = Mesh> {
    (3usize..24).prop_flat_map(|n| {
        let positions = prop::collection::vec(prop::array::uniform3(0u8..3), n);
        let triangles = prop::collection::vec(prop::array::uniform3(0..n as u32), 1..48);
        (positions, triangles).prop_map(|(p, t)| Mesh {
            positions: p.into_iter().map(|c| c.map(|x| x as f64 * 0.5)).collect(),
            triangles: t,
        })
    })
}

fn report_adds_up(m: &Mesh, out: &Mesh, r: &CleanReport) {
    assert_eq!(
        (r.input_faces, r.output_faces, r.output_vertices),
        (m.triangles.len(), out.triangles.len(), out.positions.len())
    );
    let removed = r.degenerate_faces_removed
        + r.duplicate_faces_removed
        + r.faces_removed_for_illegal_edges
        + r.faces_removed_non_orientable
        + r.faces_removed_small_components;
    assert_eq!(out.triangles.len(), m.triangles.len() - removed);
    assert_eq!(
        out.positions.len(),
        m.positions.len() + r.vertices_added_by_split - r.unreferenced_vertices_removed
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn random_soups_clean_to_manifolds(m in soup(), tolerance in prop::sample::select(vec![0.0, 0.6, 1.0])) {
        for options in [
            CleanOptions { weld_tolerance: Some(tolerance), ..CleanOptions::default() },
            CleanOptions { min_component_area_ratio: Some(0.3), ..CleanOptions::default() },
        ] {
            match clean(&m, &options) {
                Ok((out, report)) => {
                    report_adds_up(&m, &out, &report);
                    let he = HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject);
                    prop_assert!(he.is_ok(), "{:?} -> {:?}: {:?}", m, out, he.err());
                    let he = he.unwrap();
                    prop_assert!(he.check_invariants().is_ok(), "{:?}", he.check_invariants());
                    prop_assert!(directed_edges_unique(&out));
                    prop_assert_eq!(report.output_vertices, he.n_vertices());
                }
                Err(e) => prop_assert!(matches!(e, Error::NoFaces { .. }), "{:?}", e),
            }
        }
    }

    #[test]
    fn non_destructive_only_drops_degenerate_and_duplicate_faces(m in soup()) {
        match clean(&m, &CleanOptions::non_destructive()) {
            Ok((out, r)) => {
                report_adds_up(&m, &out, &r);
                prop_assert_eq!(out.triangles.len(), m.triangles.len() - r.degenerate_faces_removed - r.duplicate_faces_removed);
                prop_assert_eq!(&out.positions, &m.positions);
            }
            Err(e) => prop_assert!(matches!(e, Error::NoFaces { .. }), "{:?}", e),
        }
    }

    #[test]
    fn duplicate_faces_match_brute_force(m in soup(), keep_degenerate in any::<bool>()) {
        let options = CleanOptions {
            weld_tolerance: None,
            weld_only_joining_edges: false,
            remove_degenerate_faces: !keep_degenerate,
            remove_duplicate_faces: true,
            resolve_illegal_edges: false,
            fix_orientation: false,
            remove_non_orientable: false,
            min_component_area_ratio: None,
            split_nonmanifold_vertices: false,
            remove_unreferenced_vertices: false,
        };
        let key = |t: &[u32; 3]| {
            let mut k = *t;
            k.sort_unstable();
            k
        };
        // the first face of each vertex set stays, in order
        let mut seen = std::collections::HashSet::new();
        let expected: Vec<[u32; 3]> = m
            .triangles
            .iter()
            .filter(|t| keep_degenerate || (t[0] != t[1] && t[1] != t[2] && t[2] != t[0]))
            .filter(|t| seen.insert(key(t)))
            .copied()
            .collect();
        match clean(&m, &options) {
            Ok((out, _)) => prop_assert_eq!(out.triangles, expected),
            Err(e) => prop_assert!(matches!(e, Error::NoFaces { .. }) && expected.is_empty(), "{:?}", e),
        }
    }

    #[test]
    fn any_options_give_a_valid_mesh(m in soup(), flags in prop::array::uniform9(any::<bool>()), weld in 0usize..3) {
        let options = CleanOptions {
            weld_tolerance: [None, Some(0.0), Some(0.5)][weld],
            weld_only_joining_edges: flags[8],
            remove_degenerate_faces: flags[0],
            remove_duplicate_faces: flags[1],
            resolve_illegal_edges: flags[2],
            fix_orientation: flags[3],
            remove_non_orientable: flags[4],
            min_component_area_ratio: flags[5].then_some(0.5),
            split_nonmanifold_vertices: flags[6],
            remove_unreferenced_vertices: flags[7],
        };
        match clean(&m, &options) {
            Ok((out, report)) => {
                prop_assert!(out.validate().is_ok());
                report_adds_up(&m, &out, &report);
                // these four steps alone make any soup manifold and oriented
                if options.resolve_illegal_edges
                    && options.fix_orientation
                    && options.remove_non_orientable
                    && options.split_nonmanifold_vertices
                {
                    let he = HalfEdgeMesh::build(&out, NonManifoldPolicy::Reject);
                    prop_assert!(he.is_ok(), "{:?} {:?} -> {:?}", options, m, he.err());
                    prop_assert!(he.unwrap().check_invariants().is_ok());
                }
            }
            Err(e) => prop_assert!(matches!(e, Error::NoFaces { .. }), "{:?}", e),
        }
    }

    #[test]
    fn tolerance_welding_matches_brute_force(
        points in prop::collection::vec(prop::array::uniform3(0.0f64..1.0), 3..60),
        tolerance in 0.01f64..0.4,
    ) {
        // one face so that the mesh is valid; kept even if it degenerates
        let m = Mesh::new(points.clone(), vec![[0, 1, 2]]).unwrap();
        let options = CleanOptions {
            weld_tolerance: Some(tolerance),
            remove_degenerate_faces: false,
            ..CleanOptions::default()
        };
        let (_, report) = clean(&m, &options).unwrap();
        // groups of the graph "at most `tolerance` apart", by repeated relabelling
        let n = points.len();
        let mut group: Vec<usize> = (0..n).collect();
        let close = |a: usize, b: usize| {
            let d: f64 = (0..3).map(|k| (points[a][k] - points[b][k]).powi(2)).sum();
            d <= tolerance * tolerance
        };
        let mut changed = true;
        while changed {
            changed = false;
            for a in 0..n {
                for b in 0..n {
                    if close(a, b) && group[b] < group[a] {
                        group[a] = group[b];
                        changed = true;
                    }
                }
            }
        }
        let groups = (0..n).filter(|&v| group[v] == v).count();
        prop_assert_eq!(report.vertices_welded, n - groups);
    }

    #[test]
    fn cleaning_is_idempotent(m in soup()) {
        if let Ok((once, _)) = clean(&m, &CleanOptions::default()) {
            let (twice, r) = clean(&once, &CleanOptions::default()).expect("a clean mesh cleans");
            prop_assert_eq!(&twice, &once);
            prop_assert_eq!(r.faces_flipped + r.faces_removed_for_illegal_edges + r.faces_removed_non_orientable, 0);
        }
    }
}

// ---- real models -------------------------------------------------------------------

fn models_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/models");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: ../shared/data/models not found");
        None
    }
}

/// A minimal OBJ reader: `v` and `f` lines, polygons fan-triangulated, `a/b/c` tokens and
/// negative (relative) indices. Positions are not welded.
fn read_obj(path: &std::path::Path) -> Mesh {
    let text = std::fs::read_to_string(path).expect("readable OBJ");
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for line in text.lines() {
        let mut tokens = line.split_whitespace();
        match tokens.next() {
            Some("v") => {
                let c: Vec<f64> = tokens
                    .take(3)
                    .map(|x| x.parse().expect("coordinate"))
                    .collect();
                positions.push([c[0], c[1], c[2]]);
            }
            Some("f") => {
                let polygon: Vec<u32> = tokens
                    .map(|tok| {
                        let i: i64 = tok.split('/').next().unwrap_or("").parse().expect("index");
                        (if i < 0 {
                            positions.len() as i64 + i
                        } else {
                            i - 1
                        }) as u32
                    })
                    .collect();
                for k in 1..polygon.len().saturating_sub(1) {
                    triangles.push([polygon[0], polygon[k], polygon[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Mesh::new(positions, triangles).expect("valid OBJ mesh")
}

#[test]
fn obj_reader_handles_slashes_polygons_and_negative_indices() {
    let path = std::env::temp_dir().join(format!("holefill-clean-{}.obj", std::process::id()));
    std::fs::write(
        &path,
        "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1/1 2//1 3 -1\n",
    )
    .unwrap();
    let m = read_obj(&path);
    std::fs::remove_file(&path).ok();
    assert_eq!(m.positions.len(), 4);
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
}

#[test]
fn beetle_cleans_to_a_consistent_manifold() {
    let Some(dir) = models_dir() else { return };
    let m = read_obj(&dir.join("beetle.obj"));
    assert_eq!(m.triangles.len(), 2053);
    let (out, report) = run(&m, &CleanOptions::default());
    eprintln!("beetle: {report:#?}");
    // The model's README says "33 components, 47 non-manifold edges": 47 edges carry three
    // faces, and the 33 pieces are counted trimesh's way, joining faces only across edges
    // with exactly two faces. Joined across every shared edge there are 2 components.
    assert_eq!(report.illegal_edges, 47);
    assert_eq!(report.manifold_components, 33);
    assert_eq!(report.components, 2);
    assert!(
        report.faces_removed_for_illegal_edges >= 1 && report.faces_removed_for_illegal_edges <= 47
    );
    assert_manifold(&out);
}

#[test]
fn every_model_cleans_to_a_consistent_manifold() {
    let Some(dir) = models_dir() else { return };
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("models folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "obj"))
        .collect();
    entries.sort();
    for path in entries {
        let m = read_obj(&path);
        let (out, report) = run(&m, &CleanOptions::default());
        let he = assert_manifold(&out);
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        eprintln!(
            "{name}: {} -> {} faces, {} components, {} illegal edges, {} flipped, {} boundary loops",
            report.input_faces,
            report.output_faces,
            report.components,
            report.illegal_edges,
            report.faces_flipped,
            he.boundary_loops().len()
        );
        if he.boundary_loops().is_empty() {
            assert!(
                signed_volume(&out) > 0.0,
                "{name}: closed result faces inward"
            );
        }
    }
}
