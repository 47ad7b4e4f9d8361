//! The SPEC §5 search (steps 2–7) from one passing state, with §5.4's estimates: the
//! forward run (`pipeline.rs`), then the boundary made exact, then the bisection.
//!
//! ```text
//! forward run: checkpoints (estimated), patience       -> best, first failure F
//! (c) F estimated: measure F exactly; passes -> resume the forward run from F (repeat)
//! lo := best, hi := F (exact failure; none when the floor passed)
//! loop:
//!     while hi - lo > resolution:                         bisection by replay from lo
//!         mid; estimate it where very dense (density.rs), else exact (incremental from
//!         the last probe), and exact once an exact value contradicted an estimate; an
//!         estimate within ESTIMATE_MARGIN of the bound decides nothing: that probe is
//!         measured exactly
//!         pass -> lo := mid  else  hi := mid
//!     (b) hi estimated: measure exactly; passes -> exact mode, lo := hi,
//!                                                  hi := the failing state above it
//!     (a) lo not measured from scratch: measure it exactly from scratch; fails ->
//!         exact mode, hi := lo, lo := the 1st, 2nd, 4th, ... passing state below it
//!         that passes exactly (replayed from the start; the start itself passes)
//!     otherwise: the output is lo, verified from scratch
//! ```
//!
//! So the chosen state's values are exact from scratch and within every bound, the state
//! just past it is exact, and the search goes on from exact values wherever they
//! contradict an estimate. Exact values of large states come from the shared incremental
//! evaluator (which follows the states it is shown), of small ones from scratch on the
//! compacted mesh; with estimates off every value is exact already and only the
//! from-scratch check of the output remains (a value within ~1e-13 of a bound could fail
//! it, and the search then goes on below it the same way).

use crate::checkpoint::{ms, BudgetStop, BudgetTimes, Checkpoint, CheckpointKind};
use crate::evaluator::Link;
use crate::measures::{Measured, Measures};
use crate::pipeline::{forward, is_small, Ahead, Schedule, Snapshot};
use crate::BudgetError;
use sidm_qem::{CollapseRecord, Decimator};
use std::collections::BTreeSet;
use std::time::Instant;

/// The search's schedule and the bisection's `resolution` (`None`: 1 % of the failing
/// segment).
pub(crate) struct Search {
    pub(crate) schedule: Schedule,
    pub(crate) resolution: Option<usize>,
}

/// What [`Search::run`] found.
pub(crate) struct Found {
    /// The largest reduction within every bound; its checkpoint holds exact values.
    pub(crate) chosen: Snapshot,
    /// The metrics, following the last state they measured.
    pub(crate) measures: Measures,
    /// The start, every batch checkpoint and the final state, in order.
    pub(crate) checkpoints: Vec<Checkpoint>,
    pub(crate) bisection: Vec<Checkpoint>,
    pub(crate) stop: BudgetStop,
    /// Every phase but `init` (the caller's).
    pub(crate) times: BudgetTimes,
}

impl Search {
    /// A checkpoint every `batch` of the `source_faces` (at least one face).
    pub(crate) fn new(batch: f64, patience: usize, resolution: Option<usize>, source_faces: usize) -> Search {
        let every = ((batch * source_faces as f64).ceil() as usize).max(1);
        Search { schedule: Schedule { every, patience, source_faces }, resolution }
    }

    /// The first batch of a search from `source`.
    pub(crate) fn ahead(&self, source: &Decimator) -> Ahead {
        crate::pipeline::ahead(source, self.schedule.every)
    }

    /// The search from the passing state `start` (its values exact from scratch, or the
    /// source); `ahead`: its first batch collapsed already ([`Search::ahead`]).
    pub(crate) fn run(
        &self,
        start: Snapshot,
        ahead: Option<Ahead>,
        measures: Measures,
        progress: &mut dyn FnMut(&Checkpoint),
    ) -> Result<Found, BudgetError> {
        let origin = start.decimator.face_count();
        let fw = forward(&self.schedule, origin, start.clone(), ahead, measures, progress)?;
        let mut boundary = Boundary {
            search: self,
            records: Vec::new(),
            scratch: BTreeSet::from([start.checkpoint.collapses]),
            start,
            measures: fw.measures,
            lower: Vec::new(),
            upper: Vec::new(),
            exact: false,
            guard_binds: false,
            bisection: Vec::new(),
            bisection_ms: 0.0,
            verify_ms: 0.0,
        };
        let mut times = fw.times;
        let (mut checkpoints, mut best, mut first_fail, mut end, mut stopped) =
            (fw.checkpoints, fw.best, fw.first_fail, fw.end, fw.stopped);
        // (c) The first failure after the best state, exact; if it passes, go on from it.
        let tv = Instant::now();
        while let Some(f) = first_fail.take_if(|f| f.checkpoint.estimated) {
            let c = boundary.exactly(&f.decimator, &f.checkpoint, &mut checkpoints)?;
            let f = Snapshot { decimator: f.decimator, checkpoint: c };
            if !c.passed {
                first_fail = Some(f);
                break;
            }
            // The run resumes from F: what it measured after F is measured again.
            let at = checkpoints.iter().position(|x| x.collapses == c.collapses).expect("measured");
            checkpoints.truncate(at);
            let lent = boundary.start_measures();
            let measures = std::mem::replace(&mut boundary.measures, lent);
            let again = forward(&self.schedule, origin, f, None, measures, progress)?;
            checkpoints.extend(again.checkpoints);
            add_times(&mut times, &again.times);
            (best, first_fail, end, stopped) = (again.best, again.first_fail, again.end, again.stopped);
            boundary.measures = again.measures;
        }
        boundary.verify_ms += ms(tv);
        let stop = match (&first_fail, stopped) {
            (Some(_), _) | (None, true) => BudgetStop::BudgetExceeded,
            (None, false) if end.stats().reached_target => BudgetStop::FloorReached,
            (None, false) => BudgetStop::NoValidCollapse,
        };
        boundary.records = end.records().to_vec();
        // Going below the best state rebuilds the passing checkpoints before it.
        boundary.lower = checkpoints
            .iter()
            .filter(|c| c.passed && c.collapses < best.checkpoint.collapses)
            .copied()
            .collect();
        let hi = first_fail.map(|f| f.checkpoint);
        let (chosen, past) = boundary.settle(best, hi, &mut checkpoints)?;
        // Some state after the chosen one failed (even if the floor was reached later).
        let stop = if past.is_some() { BudgetStop::BudgetExceeded } else { stop };
        times.bisection = boundary.bisection_ms;
        times.verify = boundary.verify_ms;
        Ok(Found {
            chosen,
            measures: boundary.measures,
            checkpoints,
            bisection: boundary.bisection,
            stop,
            times,
        })
    }
}

fn add_times(into: &mut BudgetTimes, t: &BudgetTimes) {
    into.collapse += t.collapse;
    into.saliency += t.saliency;
    into.image += t.image;
    into.geometric += t.geometric;
}

/// What one round of the boundary search decided.
enum Step {
    /// Bisect again between these.
    Again(Snapshot, Option<Checkpoint>),
    /// The chosen state (exact values) and the state above it.
    Done(Snapshot, Option<Checkpoint>),
}

/// The boundary search after the forward run (see the module docs).
struct Boundary<'a> {
    search: &'a Search,
    /// Every collapse from the source to the last state measured.
    records: Vec<CollapseRecord>,
    /// The collapse counts of the states measured exactly from scratch (the start too).
    scratch: BTreeSet<usize>,
    /// The search's start (exact, passing).
    start: Snapshot,
    measures: Measures,
    /// Passing states below the current `lo` (ascending), to fall back on.
    lower: Vec<Checkpoint>,
    /// Failing states above the current `hi` (descending), to go up to.
    upper: Vec<Checkpoint>,
    /// An exact value contradicted an estimate: every probe from now on is exact.
    exact: bool,
    /// The guarding error bound failed where the budgets held: every exact value from now
    /// on includes the Hausdorff max.
    guard_binds: bool,
    bisection: Vec<Checkpoint>,
    bisection_ms: f64,
    verify_ms: f64,
}

impl Boundary<'_> {
    /// A copy of the metrics' constants (while the shared ones are lent to a resumed run).
    fn start_measures(&self) -> Measures {
        self.measures.copy(false)
    }

    /// Steps (b) and (a) around the bisection until the state below the boundary is exact
    /// from scratch and the one above it exact: that state (its checkpoint holds the exact
    /// values) and the state above it (`None`: nothing after it failed).
    fn settle(
        &mut self,
        mut lo: Snapshot,
        mut hi: Option<Checkpoint>,
        checkpoints: &mut [Checkpoint],
    ) -> Result<(Snapshot, Option<Checkpoint>), BudgetError> {
        loop {
            let tb = Instant::now();
            let bisected = self.bisect(&mut lo, &mut hi, checkpoints);
            self.bisection_ms += ms(tb);
            bisected?;
            let tv = Instant::now();
            let step = self.step(lo, hi, checkpoints);
            self.verify_ms += ms(tv);
            match step? {
                Step::Again(l, h) => (lo, hi) = (l, h),
                Step::Done(snap, h) => return Ok((snap, h)),
            }
        }
    }

    /// One round of (b) then (a) (module docs).
    fn step(
        &mut self,
        lo: Snapshot,
        mut hi: Option<Checkpoint>,
        checkpoints: &mut [Checkpoint],
    ) -> Result<Step, BudgetError> {
        // (b) The state just past the boundary, exact.
        if let Some(h) = hi.filter(|h| h.estimated) {
            let state = self.replayed(&lo, h.collapses)?;
            let c = self.exactly(&state, &h, checkpoints)?;
            if c.passed {
                self.exact = true;
                self.lower.push(lo.checkpoint);
                return Ok(Step::Again(Snapshot { decimator: state, checkpoint: c }, self.upper.pop()));
            }
            hi = Some(c);
        }
        // (a) The chosen state, exact from scratch.
        let c = self.scratch_checked(&lo.decimator, &lo.checkpoint, checkpoints)?;
        if !c.passed {
            self.exact = true;
            if let Some(h) = hi {
                self.upper.push(h);
            }
            return self.walk_down(c, checkpoints);
        }
        Ok(Step::Done(Snapshot { decimator: lo.decimator, checkpoint: c }, hi))
    }

    /// The chosen state `fail` failed exactly: the passing states below it are measured
    /// exactly, the 1st, 2nd, 4th, ... further down, until one passes (the start does);
    /// the bisection goes on between it and the lowest failure above it.
    fn walk_down(
        &mut self,
        mut fail: Checkpoint,
        checkpoints: &mut [Checkpoint],
    ) -> Result<Step, BudgetError> {
        let mut stride = 1;
        loop {
            let k = self.lower.len().saturating_sub(stride);
            let below = self.lower.get(k).copied().filter(|c| c.collapses > self.start.checkpoint.collapses);
            self.lower.truncate(k);
            let Some(below) = below else { return Ok(Step::Again(self.start.clone(), Some(fail))) };
            let d = self.replayed(&self.start, below.collapses)?;
            let c = if below.estimated {
                self.exactly(&d, &below, checkpoints)?
            } else if self.guard_binds {
                let c = self.measures.with_hausdorff(&d, below)?;
                self.record(c, checkpoints);
                c
            } else {
                below
            };
            if c.passed {
                return Ok(Step::Again(Snapshot { decimator: d, checkpoint: c }, Some(fail)));
            }
            self.upper.push(fail);
            fail = c;
            stride *= 2;
        }
    }

    /// Bisection between `lo` (passing) and `hi` (failing) by replay from `lo`, down to
    /// the resolution.
    fn bisect(
        &mut self,
        lo: &mut Snapshot,
        hi: &mut Option<Checkpoint>,
        checkpoints: &mut [Checkpoint],
    ) -> Result<(), BudgetError> {
        let Some(h) = *hi else { return Ok(()) };
        let base = lo.checkpoint.collapses;
        let width = h.collapses - base;
        let resolution = self.search.resolution.unwrap_or(((width as f64) * 0.01).ceil() as usize).max(1);
        let (mut a, mut b) = (0usize, width);
        while b - a > resolution {
            let mid = a + (b - a) / 2;
            let mut state = lo.clone();
            state.decimator.replay(&self.records[base + a..base + mid])?;
            let c = self.probe(&state.decimator, checkpoints)?;
            if c.passed {
                a = mid;
                self.lower.push(lo.checkpoint);
                state.checkpoint = c;
                *lo = state;
            } else {
                b = mid;
                if let Some(old) = hi.replace(c) {
                    self.upper.push(old);
                }
            }
        }
        Ok(())
    }

    /// A bisection probe, recorded: exact once an exact value contradicted an estimate;
    /// otherwise as the checkpoints are measured (estimated where dense), and an estimate
    /// too close to a bound to decide is measured exactly too.
    fn probe(&mut self, d: &Decimator, checkpoints: &mut [Checkpoint]) -> Result<Checkpoint, BudgetError> {
        let source_faces = self.search.schedule.source_faces;
        if !self.exact && self.measures.estimates_probe(d) {
            let m = self.measures.copy(true).measure_compact(d)?;
            let c = self.measures.checkpoint(CheckpointKind::Bisection, d, source_faces, &m);
            self.bisection.push(c);
            return if m.decisive { Ok(c) } else { self.exactly(d, &c, checkpoints) };
        }
        let m = self.exact_value(d)?;
        let c = self.measures.checkpoint(CheckpointKind::Bisection, d, source_faces, &m);
        let c = if self.guard_binds { self.measures.with_hausdorff(d, c)? } else { c };
        self.bisection.push(c);
        Ok(c)
    }

    /// The exact values of `d`'s state: small states from scratch on the compacted mesh,
    /// others by the shared evaluator (incremental from the last state it measured).
    fn exact_value(&mut self, d: &Decimator) -> Result<Measured, BudgetError> {
        if is_small(d) {
            self.scratch.insert(d.collapses());
            self.measures.measure_exact(d)
        } else {
            self.measures.measure_linked(d, Link::none())
        }
    }

    /// `c`, the record of `d`'s state, measured exactly (see [`Self::exact_value`]) and
    /// recorded.
    fn exactly(
        &mut self,
        d: &Decimator,
        c: &Checkpoint,
        checkpoints: &mut [Checkpoint],
    ) -> Result<Checkpoint, BudgetError> {
        let m = self.exact_value(d)?;
        let c = self.measures.upgrade(c, &m);
        let c = if self.guard_binds { self.measures.with_hausdorff(d, c)? } else { c };
        self.record(c, checkpoints);
        Ok(c)
    }

    /// `c`, the record of `d`'s state, exact from scratch (SPEC §5.4 (a)): measured on the
    /// compacted mesh unless it was already, then held to a guarding error bound.
    fn scratch_checked(
        &mut self,
        d: &Decimator,
        c: &Checkpoint,
        checkpoints: &mut [Checkpoint],
    ) -> Result<Checkpoint, BudgetError> {
        let c = if self.scratch.insert(c.collapses) {
            let m = self.measures.measure_exact(d)?;
            self.measures.upgrade(c, &m)
        } else {
            *c
        };
        let budgets_hold = c.passed;
        let c = self.measures.with_hausdorff(d, c)?;
        self.guard_binds |= budgets_hold && !c.passed;
        self.record(c, checkpoints);
        Ok(c)
    }

    /// The state `collapses` reached by replay from `base` (which is not past it).
    fn replayed(&self, base: &Snapshot, collapses: usize) -> Result<Decimator, BudgetError> {
        let mut d = base.decimator.clone();
        d.replay(&self.records[base.checkpoint.collapses..collapses])?;
        Ok(d)
    }

    /// Replace the record of a re-measured state (a checkpoint or a bisection probe).
    fn record(&mut self, c: Checkpoint, checkpoints: &mut [Checkpoint]) {
        let same = |x: &&mut Checkpoint| x.collapses == c.collapses && x.kind == c.kind;
        if let Some(x) = checkpoints.iter_mut().chain(self.bisection.iter_mut()).find(same) {
            *x = c;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::budget::simplify_with;
    use crate::{BudgetOptions, BudgetResult, BudgetStop, Checkpoint, Estimates};
    use sidm_mesh::{shapes, Mesh};
    use sidm_qem::DecimateOptions;
    use sidm_saliency::{compare, CompareOptions};

    fn asteroid() -> Mesh {
        sidm_mesh::clean(shapes::asteroid(4)).unwrap().0
    }

    /// A budgeted run on the asteroid whose estimated SIDM values are off by `offset`.
    fn run(m: &Mesh, budget: f64, offset: f64, estimates: Estimates) -> BudgetResult {
        let opts = BudgetOptions {
            budget: Some(budget),
            batch: 0.1,
            max_error: None,
            estimates,
            ..Default::default()
        };
        let floor = DecimateOptions { ratio: 0.02, ..Default::default() };
        let adjust = |ms: &mut crate::measures::Measures| {
            ms.offset = offset;
            ms.always_estimate = true;
        };
        simplify_with(m, &floor, &opts, &mut |_| {}, &adjust).unwrap()
    }

    /// SPEC §5.4 (a), (b), (d): the output is exact from scratch and within the budget, the
    /// state just past it is exact and fails, and every entry says whether it is estimated.
    fn check_boundary(m: &Mesh, r: &BudgetResult, budget: f64) {
        assert!(!r.chosen.estimated && r.chosen.passed, "{:?}", r.chosen);
        let cmp = compare(
            (&m.positions, &m.faces),
            (&r.mesh.positions, &r.mesh.faces),
            &CompareOptions { bins: r.bins, ..Default::default() },
        )
        .unwrap();
        assert_eq!(Some(cmp.sidm), r.sidm);
        assert!(cmp.sidm <= budget);
        let all: Vec<&Checkpoint> = r.checkpoints.iter().chain(&r.bisection).collect();
        let past = all.iter().filter(|c| c.collapses > r.chosen.collapses).min_by_key(|c| c.collapses);
        match past {
            Some(p) => assert!(!p.estimated && !p.passed, "past the output: {p:?}"),
            None => assert_eq!(r.stop, BudgetStop::FloorReached),
        }
        // A state re-measured exactly keeps the estimate it was first judged by.
        for c in all {
            assert!(!(c.estimated && c.estimate.is_some()), "{c:?}");
        }
    }

    #[test]
    fn estimated_and_exact_loops_agree_where_the_estimates_are_clear_of_the_budget() {
        // The asteroid's single-precision estimates differ from the exact values by up to
        // ~1e-2 (few vertices, few bins): the loops take the same checkpoint verdicts where
        // the estimates are clear of the budget, and both outputs hold it exactly.
        let m = asteroid();
        let exact = run(&m, 0.03, 0.0, Estimates::Off);
        let estimated = run(&m, 0.03, 0.0, Estimates::On);
        check_boundary(&m, &estimated, 0.03);
        check_boundary(&m, &exact, 0.03);
        assert!(estimated.checkpoints[1..].iter().any(|c| c.estimated));
        for (e, x) in estimated.checkpoints.iter().zip(&exact.checkpoints) {
            assert_eq!(e.collapses, x.collapses);
            let clear = e.sidm.is_some_and(|s| (s - 0.03).abs() > 0.015);
            assert!(!clear || e.passed == x.passed, "{e:?} vs {x:?}");
        }
        let (a, b) = (estimated.mesh.faces.len(), exact.mesh.faces.len());
        assert!(a.abs_diff(b) <= b / 10, "{a} vs {b} faces");
    }

    #[test]
    fn estimates_that_fail_too_early_are_overruled_by_exact_values() {
        // Every estimate 0.045 too high: the first failure is measured exactly, passes, and the
        // run goes on from it (c); the output is where the exact values put it.
        let m = asteroid();
        let exact = run(&m, 0.05, 0.0, Estimates::Off);
        let r = run(&m, 0.05, 0.045, Estimates::On);
        check_boundary(&m, &r, 0.05);
        let overruled =
            r.checkpoints.iter().filter(|c| c.estimate.is_some_and(|e| !e.passed) && c.passed).count();
        assert!(overruled >= 1, "{:#?}", r.checkpoints);
        assert!(
            r.mesh.faces.len() <= exact.mesh.faces.len() + exact.mesh.faces.len() / 10,
            "{} vs {}",
            r.mesh.faces.len(),
            exact.mesh.faces.len()
        );
    }

    #[test]
    fn estimates_that_pass_too_late_are_overruled_by_exact_values() {
        // Every estimate 0.03 too low: the chosen state fails exactly and the search goes on
        // below it from exact values (a).
        let m = asteroid();
        let exact = run(&m, 0.02, 0.0, Estimates::Off);
        let r = run(&m, 0.02, -0.03, Estimates::On);
        check_boundary(&m, &r, 0.02);
        let all = r.checkpoints.iter().chain(&r.bisection);
        let overruled = all.filter(|c| c.estimate.is_some_and(|e| e.passed) && !c.passed).count();
        assert!(overruled >= 1, "{:#?} {:#?}", r.checkpoints, r.bisection);
        assert!(
            r.mesh.faces.len() >= exact.mesh.faces.len() - exact.mesh.faces.len() / 10,
            "{} vs {}",
            r.mesh.faces.len(),
            exact.mesh.faces.len()
        );
    }
}
