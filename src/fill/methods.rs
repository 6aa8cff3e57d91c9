//! The fill methods run on one hole, each at most once.

use super::context::Context;
use super::report::{FillMethod, MethodAttempt};
use super::cdt::cdt;
use super::minweight::min_weight;
use super::{afm, split};
use crate::holes::Hole;
use crate::patch::{Declined, Patch};

fn run_method(
    ctx: &Context<'_>,
    method: FillMethod,
    hole: &Hole,
) -> std::result::Result<Patch, Declined> {
    match method {
        FillMethod::Cdt => cdt(ctx.he, hole),
        FillMethod::Split => split::split_with_index(ctx.he, hole, &ctx.index),
        FillMethod::MinWeight => min_weight(ctx.he, hole),
        FillMethod::Afm => afm::advancing_front(ctx.he, hole, false),
        FillMethod::Eafm => afm::advancing_front(ctx.he, hole, true),
        FillMethod::Auto => Err(Declined::new("auto is not a method of its own")),
    }
}

/// The patch of each method for one hole, made on first use and shared by its plain and
/// inflated attempts.
#[derive(Default)]
pub(super) struct RawPatches {
    made: Vec<(FillMethod, std::result::Result<Patch, Declined>)>,
}

impl RawPatches {
    pub(super) fn get(
        &mut self,
        ctx: &Context<'_>,
        method: FillMethod,
        hole: &Hole,
    ) -> std::result::Result<Patch, Declined> {
        if let Some((_, made)) = self.made.iter().find(|(m, _)| *m == method) {
            return made.clone();
        }
        let made = run_method(ctx, method, hole);
        self.made.push((method, made.clone()));
        made
    }

    /// The first of `earlier` whose patch is `method`'s (both made): every attempt on it
    /// ends as that one's did (all methods give a 3-edge loop its one triangle).
    fn same_as(&self, method: FillMethod, earlier: &[FillMethod]) -> Option<FillMethod> {
        let patch = |m: FillMethod| {
            self.made
                .iter()
                .find(|(made, _)| *made == m)
                .and_then(|(_, p)| p.as_ref().ok())
        };
        let own = patch(method)?;
        earlier.iter().copied().find(|&e| e != method && patch(e) == Some(own))
    }

    /// Whether `method`'s patch repeats one of the `earlier` methods' ([`Self::same_as`]);
    /// if so the attempt is recorded in `tried` as declined for that, and need not run.
    pub(super) fn repeats_earlier(
        &self,
        method: FillMethod,
        earlier: &[FillMethod],
        inflated: bool,
        tried: &mut Vec<MethodAttempt>,
    ) -> bool {
        let Some(twin) = self.same_as(method, earlier) else {
            return false;
        };
        tried.push(MethodAttempt {
            method,
            inflated,
            declined: Some(format!("the same patch as {}'s", twin.name())),
        });
        true
    }
}
