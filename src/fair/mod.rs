//! Fairing of a patch: its new vertices move to the smoothest surface that the fixed
//! vertices around it allow, by one sparse solve (a few for implicit fairing).
//!
//! Four energies, chosen by [`Fairing`]:
//!
//! - [`Fairing::Implicit`] — M. Desbrun, M. Meyer, P. Schröder, A. H. Barr, *Implicit
//!   fairing of irregular meshes using diffusion and curvature flow*, SIGGRAPH 1999: a few
//!   backward-Euler steps of the diffusion `∂x/∂t = λ L(x)` with the scale-dependent
//!   umbrella operator `L(x_i) = 2/E Σ_j (x_j − x_i)/|e_ij|`, `E = Σ_j |e_ij|` (the fairing
//!   of the water-tight paper of Liu, Burschka & Hirzinger);
//! - [`Fairing::Harmonic`] — the membrane energy `∫|∇x|²`: `L x = 0` at the new vertices,
//!   with the cotangent Laplacian of U. Pinkall, K. Polthier, *Computing discrete minimal
//!   surfaces and their conjugates*, Experimental Mathematics 2 (1993);
//! - [`Fairing::Biharmonic`] — the thin-plate energy `∫|Δx|²`: `L M⁻¹ L x = 0`
//!   at the new vertices, with the Voronoi mass matrix `M` of M. Meyer, M. Desbrun,
//!   P. Schröder, A. H. Barr, *Discrete differential-geometry operators for triangulated
//!   2-manifolds*, VisMath 2002. The Laplacian at the loop vertices sees the mesh faces
//!   around them, so the loop and the mesh's first ring around it are the boundary
//!   condition and the patch meets the surface tangent-continuously (M. Botsch,
//!   L. Kobbelt, *An intuitive framework for real-time freeform modeling*, SIGGRAPH 2004);
//! - [`Fairing::Triharmonic`] — the energy `∫|∇Δx|²`: `L M⁻¹ L M⁻¹ L x = 0` at the new
//!   vertices, with the loop and two rings of the mesh as the boundary condition, so the
//!   patch meets the surface curvature-continuously (Botsch & Kobbelt 2004, the `k = 3`
//!   case); where its stronger continuity overshoots into the mesh the engine falls back
//!   to the biharmonic patch ([`Fairing::fallbacks`]);
//! - [`Fairing::Auto`] (default) — the triharmonic or the thin-plate energy per hole,
//!   whichever predicts the mesh around the hole better ([`choose_fairing`]): on smooth
//!   meshes the triharmonic patch comes closest to the removed surface, on fine or noisy
//!   scans, whose rings next to the loop carry noise rather than the shape, it continues
//!   that noise and overshoots, and the thin plate is closer (docs/BENCHMARKS.md).
//!
//! The thin-plate and triharmonic systems are assembled as the normal equations of one
//! sparse least-squares form, which also serves the choice, where the
//! loop and a zone of the mesh around it are unknowns too.
//!
//! Cotangents are clamped to `[−cot 1°, cot 1°]` and edge weights to a small positive
//! floor, so thin triangles neither blow the system up nor make it indefinite: every
//! system is symmetric positive definite and is solved by faer's sparse Cholesky
//! factorisation (`LLᵀ`) after an approximate-minimum-degree fill-reducing ordering.
//!
//! [`cotangent_laplacian`] and [`voronoi_areas`] give the same operators on a whole mesh
//! (unclamped), for the Python side.
//!
//! The parts: `operators.rs` (cotangent weights, Voronoi areas, the weighted graph),
//! `region.rs` (the patch and the mesh rings around it), `energies.rs` (the systems of the
//! energies), `solve.rs` (assembly helpers and the sparse Cholesky solve), `choice.rs`
//! ([`choose_fairing`]) and `inflate.rs` ([`inflate_patch`]).


mod choice;
mod energies;
mod inflate;
mod operators;
mod region;
mod solve;

pub use choice::choose_fairing;
pub use inflate::inflate_patch;
pub use operators::{cotangent_laplacian, voronoi_areas};
pub(crate) use operators::cotangent_edges;
pub(crate) use solve::{solve_spd, LowerColumns};

use crate::holes::Hole;
use crate::mesh::HalfEdgeMesh;
use crate::patch::{Declined, Patch};
use energies::{harmonic, implicit, polyharmonic};
use region::Region;

/// The fairing energies of [`fair_patch`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Fairing {
    /// Keep the patch as the fill method made it.
    None,
    /// Desbrun et al.'s implicit fairing with the scale-dependent umbrella operator.
    Implicit,
    /// Membrane energy (cotangent Laplacian).
    Harmonic,
    /// Thin-plate energy, tangent-continuous across the loop.
    Biharmonic,
    /// Energy of the Laplacian's gradient, curvature-continuous across the loop.
    Triharmonic,
    /// The triharmonic or the thin-plate energy, whichever predicts the mesh around the
    /// hole better ([`choose_fairing`]).
    #[default]
    Auto,
}

/// A fairing serialises as its [`Fairing::name`].
impl serde::Serialize for Fairing {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl Fairing {
    /// Every fairing.
    pub const ALL: [Fairing; 6] = [
        Fairing::None,
        Fairing::Implicit,
        Fairing::Harmonic,
        Fairing::Biharmonic,
        Fairing::Triharmonic,
        Fairing::Auto,
    ];

    /// Lower-case name, as used by the CLI, Python and reports.
    ///
    /// ```
    /// use holefill::Fairing;
    /// assert_eq!(Fairing::Biharmonic.name(), "biharmonic");
    /// assert_eq!(Fairing::from_name("none"), Some(Fairing::None));
    /// assert_eq!(Fairing::from_name("bilaplace"), None);
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Fairing::None => "none",
            Fairing::Implicit => "implicit",
            Fairing::Harmonic => "harmonic",
            Fairing::Biharmonic => "biharmonic",
            Fairing::Triharmonic => "triharmonic",
            Fairing::Auto => "auto",
        }
    }

    /// The lower-order fairings to fall back on, best first, where a patch faired with
    /// this one is rejected (its stronger continuity can overshoot into the mesh); for
    /// [`Fairing::Auto`], the fairings it chooses from.
    ///
    /// ```
    /// use holefill::Fairing;
    /// assert_eq!(Fairing::Triharmonic.fallbacks(), &[Fairing::Biharmonic]);
    /// assert!(Fairing::Harmonic.fallbacks().is_empty());
    /// ```
    pub fn fallbacks(self) -> &'static [Fairing] {
        match self {
            Fairing::Triharmonic => &[Fairing::Biharmonic],
            Fairing::Auto => &[Fairing::Triharmonic, Fairing::Biharmonic],
            _ => &[],
        }
    }

    /// The fairing with this [`Fairing::name`].
    pub fn from_name(name: &str) -> Option<Fairing> {
        Fairing::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// Solves of the thin-plate and triharmonic fairings: the cotangent weights and masses of
/// each are those of the surface the one before made (the first, of the fill method's
/// patch), so that the operator is the faired surface's rather than that of a patch lying
/// elsewhere (a CDT patch lifted from its plane). Measured on an icosphere with 5, 12 and
/// 20 % cap holes at 1×, 4× and 16× the resolution: with one solve the default's Chamfer
/// doubled from 1× to 16× (5.75 to 11.5 ×1e-3 of the diagonal at 12 %), with two it varies
/// by under 7 %; a third gains under 3 %.
const WEIGHT_SOLVES: usize = 2;

/// Fairs the new vertices of `patch` (a patch of `hole` in `mesh`) with the energy
/// `fairing`; the loop and the mesh never move, and the triangles stay as they are.
///
/// [`Fairing::Harmonic`], [`Fairing::Biharmonic`] and [`Fairing::Triharmonic`] solve one sparse symmetric positive
/// definite system (one factorisation, three right-hand sides), [`Fairing::Implicit`]
/// three; see the [module](self) for the energies, the papers and the clamping of the
/// weights. A patch without new vertices, or [`Fairing::None`], comes back unchanged. A
/// patch that does not belong to the hole, or a system the factorisation refuses, is
/// [`Declined`] with the reason.
///
/// ```
/// use holefill::{detect_holes, fair::{fair_patch, Fairing}, HalfEdgeMesh, Mesh, NonManifoldPolicy, Patch};
/// // a flat square ring around a square hole, and a patch with one new vertex off the plane
/// let mut positions = Vec::new();
/// for (x, y) in [(0., 0.), (3., 0.), (3., 3.), (0., 3.), (1., 1.), (2., 1.), (2., 2.), (1., 2.)] {
///     positions.push([x, y, 0.0]);
/// }
/// let triangles = vec![
///     [0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7],
/// ];
/// let mesh = Mesh::new(positions, triangles).unwrap();
/// let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap();
/// let hole = detect_holes(&he).into_iter().find(|h| !h.is_outer_border).unwrap();
/// let patch = Patch {
///     boundary: hole.vertices.clone(),
///     interior: vec![[1.5, 1.5, 0.7]],
///     triangles: vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]],
/// };
/// let faired = fair_patch(&he, &hole, &patch, Fairing::Biharmonic).unwrap();
/// assert!(faired.interior[0][2].abs() < 1e-12);
/// assert_eq!(faired.triangles, patch.triangles);
/// ```
pub fn fair_patch(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    patch: &Patch,
    fairing: Fairing,
) -> Result<Patch, Declined> {
    if fairing == Fairing::None {
        return Ok(patch.clone());
    }
    let fairing = if fairing == Fairing::Auto {
        choose_fairing(mesh, hole, patch)?
    } else {
        fairing
    };
    let rings = match fairing {
        Fairing::Biharmonic => 1,
        Fairing::Triharmonic => 2,
        _ => 0,
    };
    let mut region = Region::new(mesh, hole, patch, rings, &[])?;
    if region.n_free == 0 {
        return Ok(patch.clone());
    }
    let order = match fairing {
        Fairing::Biharmonic => 2,
        Fairing::Triharmonic => 3,
        _ => 0,
    };
    let interior = match fairing {
        Fairing::Harmonic => harmonic(&region, &[])?.swap_remove(0),
        Fairing::Biharmonic | Fairing::Triharmonic => {
            let nb = region.n_loop;
            for _ in 1..WEIGHT_SOLVES {
                let x = polyharmonic(&region, order, false, &[])?.swap_remove(0);
                region.points[nb..nb + region.n_free].copy_from_slice(&x[..region.n_free]);
            }
            polyharmonic(&region, order, false, &[])?.swap_remove(0)[..region.n_free].to_vec()
        }
        Fairing::Implicit => implicit(&region)?,
        Fairing::None | Fairing::Auto => return Ok(patch.clone()),
    };
    Ok(Patch {
        boundary: patch.boundary.clone(),
        interior: interior.iter().map(|p| p.to_array()).collect(),
        triangles: patch.triangles.clone(),
    })
}
