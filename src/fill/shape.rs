//! Shaping a method's patch: refined to the mesh's density and faired as the options ask,
//! with the less finished versions as fallbacks.

use super::context::Context;
use super::report::{FillMethod, FillOptions, HoleReport, MethodAttempt};
use super::validate::{validate_patch, Rejection};
use crate::fair::Fairing;
use crate::holes::Hole;
use crate::patch::Patch;
use crate::refine::{refine_patch_with, Passes};

/// What [`shape_patch`] kept of the refinement and fairing the options asked for.
pub(super) struct Shaping {
    pub(super) refined: bool,
    pub(super) fairing: Fairing,
    pub(super) note: Option<String>,
}

impl Shaping {
    /// Whether the patch is as refined as the options asked and faired with the asked
    /// fairing or one of its [`Fairing::fallbacks`] (a patch that is not faired while the
    /// options fair sends `auto` on to its other methods).
    pub(super) fn is_finished(&self, options: &FillOptions) -> bool {
        self.refined == options.refine
            && (self.fairing == options.fairing || options.fairing.fallbacks().contains(&self.fairing))
    }
}

impl HoleReport {
    /// Records that `method`'s `patch` (`inflated` or plain), shaped as `shaping` says,
    /// fills the hole.
    pub(super) fn record_fill(&mut self, method: FillMethod, inflated: bool, patch: &Patch, shaping: Shaping) {
        self.refined = shaping.refined;
        self.fairing = shaping.fairing;
        self.shape_note = shaping.note;
        self.tried.push(MethodAttempt {
            method,
            inflated,
            declined: None,
        });
        self.method = Some(method);
        self.new_vertices = patch.interior.len();
        self.new_faces = patch.triangles.len();
    }
}

/// Refines and fairs a method's patch as the options ask (refine, fair, then the
/// refinement's flips and tangential relaxation once more on the faired surface), and
/// returns the most finished version that validates: refined and faired with the asked
/// fairing, then with each lower-order fairing of [`Fairing::fallbacks`], then refined
/// only, then the method's own patch. Each version is made only when the ones before it
/// fail. The note says why a finished version was dropped.
pub(super) fn shape_patch(
    ctx: &Context<'_>,
    options: &FillOptions,
    hole: &Hole,
    raw: Patch,
) -> std::result::Result<(Patch, Shaping), Rejection> {
    let mut notes: Vec<String> = Vec::new();
    // a patch that will be faired is refined fully after fairing, and lightly before
    let faired_later = options.fairing != Fairing::None;
    let refined = if options.refine {
        let passes = if faired_later {
            Passes::BEFORE_FAIRING
        } else {
            Passes::FULL
        };
        match refine_patch_with(ctx.he, hole, &raw, options.density, passes) {
            Ok(p) => Some(p),
            Err(d) => {
                notes.push(d.reason);
                None
            }
        }
    } else {
        None
    };
    let shaping = |fairing: Fairing, notes: &[String]| Shaping {
        refined: false,
        fairing,
        note: (!notes.is_empty()).then(|| notes.join("; ")),
    };
    let base = refined.as_ref().unwrap_or(&raw);
    let asked = match options.fairing {
        Fairing::Auto => crate::fair::choose_fairing(ctx.he, hole, base).unwrap_or(Fairing::Triharmonic),
        fairing => fairing,
    };
    let fairings = std::iter::once(asked)
        .chain(asked.fallbacks().iter().copied())
        .filter(|&f| f != Fairing::None);
    for fairing in fairings {
        let faired = match crate::fair::fair_patch(ctx.he, hole, base, fairing) {
            Ok(faired) => faired,
            Err(d) => {
                notes.push(d.reason);
                continue;
            }
        };
        let finished = match &refined {
            Some(_) => {
                match refine_patch_with(ctx.he, hole, &faired, options.density, Passes::AFTER_FAIRING) {
                    Ok(p) => p,
                    Err(d) => {
                        notes.push(format!("{} patch rejected: {}", fairing.name(), d.reason));
                        continue;
                    }
                }
            }
            None => faired,
        };
        match validate_patch(ctx, hole, &finished) {
            Ok(()) => {
                let mut done = shaping(fairing, &notes);
                done.refined = refined.is_some();
                return Ok((finished, done));
            }
            Err(rejection) => notes.push(format!(
                "{} patch rejected: {}",
                fairing.name(),
                rejection.declined.reason
            )),
        }
    }
    if let Some(p) = refined {
        // refined lightly for fairing: finished here as when it is not faired
        let p = if faired_later {
            crate::refine::refine_patch(ctx.he, hole, &p, options.density).unwrap_or(p)
        } else {
            p
        };
        match validate_patch(ctx, hole, &p) {
            Ok(()) => {
                let mut done = shaping(Fairing::None, &notes);
                done.refined = true;
                return Ok((p, done));
            }
            Err(rejection) => notes.push(format!(
                "refined patch rejected: {}",
                rejection.declined.reason
            )),
        }
    }
    validate_patch(ctx, hole, &raw)?;
    Ok((raw, shaping(Fairing::None, &notes)))
}
