//! The SPEC §5 search (steps 2–7) from one passing state, with §5.4's estimates: the
//! forward run (`pipeline.rs`), then the boundary made exact, then the bisection.
//!
//! ```text
//! forward run: checkpoints (estimated), patience        -> best, first failure F after it
//! (c) F estimated: measure F exactly; passes -> resume the forward run from F (repeat)
//! lo := best, hi := F (exact failure; none when the floor passed)
//! loop:
//!     while hi - lo > resolution:                         bisection by replay from lo
//!         mid; measure (estimated; exact once an exact value contradicted one)
//!         pass -> lo := mid  else  hi := mid
//!     (b) hi estimated: measure exactly; passes -> exact mode, lo := hi,
//!                                                  hi := the failing state above it
//!     (a) lo not measured from scratch: measure it exactly from scratch; fails ->
//!         exact mode, hi := lo, lo := the passing state below it (replayed from the
//!         start; the start itself passes)
//!     otherwise: the output is lo, verified from scratch
//! ```
//!
//! So the chosen state's values are exact from scratch and within every bound, the state
//! just past it is exact, and the search goes on from exact values wherever they
//! contradict an estimate. With estimates off every value is exact already and only the
//! from-scratch check of the output remains (a value within ~1e-13 of a bound could fail
//! it, and the search then goes on below it the same way).

use crate::checkpoint::{ms, BudgetStop, BudgetTimes, Checkpoint, CheckpointKind};
use crate::evaluator::Link;
use crate::measures::{Measured, Measures};
use crate::pipeline::{forward, is_small, Ahead, Schedule, Snapshot};
use crate::BudgetError;
use sidm_qem::{CollapseRecord, Decimator};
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

/// A state the boundary search stands on, and how its values are known.
struct Point {
    snap: Snapshot,
    exact: Exactness,
}

enum Exactness {
    /// The search's start: exact from scratch before the search (or the source itself).
    Start,
    /// Its checkpoint holds values measured exactly from scratch by this search.
    Scratch,
    /// Estimated, or exact but not from scratch.
    Other,
}

impl Exactness {
    /// How a state that is not the start is known: re-measured exactly (it keeps its
    /// estimate) or measured exactly from the start in exact mode means from scratch.
    fn of(c: &Checkpoint, exact_mode: bool) -> Exactness {
        if !c.estimated && (c.estimate.is_some() || exact_mode) {
            Exactness::Scratch
        } else {
            Exactness::Other
        }
    }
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
        let mut fw = forward(&self.schedule, origin, start.clone(), ahead, measures, progress)?;
        let mut times = fw.times;
        // (c) The first failure after the best state, exact; if it passes, go on from it.
        let tv = Instant::now();
        let mut verify_ms = 0.0;
        while let Some(f) = fw.first_fail.take_if(|f| f.checkpoint.estimated) {
            let m = fw.measures.measure_exact(&f.decimator)?;
            let c = fw.measures.upgrade(&f.checkpoint, &m);
            let at = fw.checkpoints.iter().position(|x| x.collapses == c.collapses).expect("measured");
            fw.checkpoints[at] = c;
            let f = Snapshot { decimator: f.decimator, checkpoint: c };
            if !c.passed {
                fw.first_fail = Some(f);
                break;
            }
            // The run resumes from F: what it measured after F is measured again.
            fw.checkpoints.truncate(at);
            let mut again = forward(&self.schedule, origin, f, None, fw.measures, progress)?;
            fw.checkpoints.append(&mut again.checkpoints);
            again.checkpoints = std::mem::take(&mut fw.checkpoints);
            add_times(&mut times, &again.times);
            fw = again;
        }
        verify_ms += ms(tv);
        let stop = match (&fw.first_fail, fw.stopped) {
            (Some(_), _) | (None, true) => BudgetStop::BudgetExceeded,
            (None, false) if fw.end.stats().reached_target => BudgetStop::FloorReached,
            (None, false) => BudgetStop::NoValidCollapse,
        };
        let mut boundary = Boundary {
            search: self,
            records: fw.end.records().to_vec(),
            start,
            measures: fw.measures,
            lower: Vec::new(),
            upper: Vec::new(),
            exact: false,
            bisection: Vec::new(),
            bisection_ms: 0.0,
            verify_ms,
        };
        // Going below the best state rebuilds the passing checkpoints before it.
        boundary.lower = fw
            .checkpoints
            .iter()
            .filter(|c| c.passed && c.collapses < fw.best.checkpoint.collapses)
            .copied()
            .collect();
        let exact = if fw.best.checkpoint.collapses == boundary.start.checkpoint.collapses {
            Exactness::Start
        } else {
            Exactness::of(&fw.best.checkpoint, false)
        };
        let lo = Point { snap: fw.best, exact };
        let hi = fw.first_fail.map(|f| f.checkpoint);
        let (chosen, past) = boundary.settle(lo, hi, &mut fw.checkpoints)?;
        // Some state after the chosen one failed (even if the floor was reached later).
        let stop = if past.is_some() { BudgetStop::BudgetExceeded } else { stop };
        times.bisection = boundary.bisection_ms;
        times.verify = boundary.verify_ms;
        Ok(Found {
            chosen,
            measures: boundary.measures,
            checkpoints: fw.checkpoints,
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
    Again(Point, Option<Checkpoint>),
    /// The chosen state (exact values) and the state above it.
    Done(Snapshot, Option<Checkpoint>),
}

/// The boundary search after the forward run (see the module docs).
struct Boundary<'a> {
    search: &'a Search,
    /// Every collapse from the source to the last state measured.
    records: Vec<CollapseRecord>,
    /// The search's start (exact, passing).
    start: Snapshot,
    measures: Measures,
    /// Passing states below the current `lo` (ascending), to fall back on.
    lower: Vec<Checkpoint>,
    /// Failing states above the current `hi` (descending), to go up to.
    upper: Vec<Checkpoint>,
    /// An exact value contradicted an estimate: every probe from now on is exact.
    exact: bool,
    bisection: Vec<Checkpoint>,
    bisection_ms: f64,
    verify_ms: f64,
}

impl Boundary<'_> {
    /// Steps (b) and (a) around the bisection until the state below the boundary is exact
    /// from scratch and the one above it exact: that state (its checkpoint holds the exact
    /// values) and the state above it (`None`: nothing after it failed).
    fn settle(
        &mut self,
        mut lo: Point,
        mut hi: Option<Checkpoint>,
        checkpoints: &mut [Checkpoint],
    ) -> Result<(Snapshot, Option<Checkpoint>), BudgetError> {
        loop {
            let tb = Instant::now();
            let bisected = self.bisect(&mut lo, &mut hi);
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
        lo: Point,
        mut hi: Option<Checkpoint>,
        checkpoints: &mut [Checkpoint],
    ) -> Result<Step, BudgetError> {
        // (b) The state just past the boundary, exact.
        if let Some(h) = hi.filter(|h| h.estimated) {
            let state = self.replayed(&lo.snap, h.collapses)?;
            let m = self.measures.measure_exact(&state)?;
            let c = self.measures.upgrade(&h, &m);
            self.record(c, checkpoints);
            if c.passed {
                self.exact = true;
                self.lower.push(lo.snap.checkpoint);
                let lo =
                    Point { snap: Snapshot { decimator: state, checkpoint: c }, exact: Exactness::Scratch };
                return Ok(Step::Again(lo, self.upper.pop()));
            }
            hi = Some(c);
        }
        // (a) The chosen state, exact from scratch.
        let c = match lo.exact {
            Exactness::Start | Exactness::Scratch => lo.snap.checkpoint,
            Exactness::Other => {
                let m = self.measures.measure_exact(&lo.snap.decimator)?;
                let c = self.measures.upgrade(&lo.snap.checkpoint, &m);
                self.record(c, checkpoints);
                c
            }
        };
        if matches!(lo.exact, Exactness::Start) {
            return Ok(Step::Done(lo.snap, hi));
        }
        if !c.passed {
            self.exact = true;
            if let Some(h) = hi {
                self.upper.push(h);
            }
            let below = self.lower.pop();
            return Ok(Step::Again(self.point_at(below)?, Some(c)));
        }
        Ok(Step::Done(Snapshot { decimator: lo.snap.decimator, checkpoint: c }, hi))
    }

    /// Bisection between `lo` (passing) and `hi` (failing) by replay from `lo`, down to
    /// the resolution; true when `lo` moved.
    fn bisect(&mut self, lo: &mut Point, hi: &mut Option<Checkpoint>) -> Result<(), BudgetError> {
        let Some(h) = *hi else { return Ok(()) };
        let base = lo.snap.checkpoint.collapses;
        let width = h.collapses - base;
        let resolution = self.search.resolution.unwrap_or(((width as f64) * 0.01).ceil() as usize).max(1);
        let (mut a, mut b) = (0usize, width);
        while b - a > resolution {
            let mid = a + (b - a) / 2;
            let mut state = lo.snap.clone();
            state.decimator.replay(&self.records[base + a..base + mid])?;
            let m = self.probe(&state.decimator)?;
            let c = self.measures.checkpoint(
                CheckpointKind::Bisection,
                &state.decimator,
                self.search.schedule.source_faces,
                &m,
            );
            self.bisection.push(c);
            if c.passed {
                a = mid;
                self.lower.push(lo.snap.checkpoint);
                state.checkpoint = c;
                let exact = Exactness::of(&c, self.exact);
                *lo = Point { snap: state, exact };
            } else {
                b = mid;
                if let Some(old) = hi.replace(c) {
                    self.upper.push(old);
                }
            }
        }
        Ok(())
    }

    /// A bisection probe: exact from scratch once an exact value contradicted an
    /// estimate; otherwise as the checkpoints are measured (estimated, or with estimates
    /// off by the shared evaluator; small states from scratch on the compacted mesh).
    fn probe(&mut self, d: &Decimator) -> Result<Measured, BudgetError> {
        if self.exact {
            self.measures.measure_exact(d)
        } else if self.measures.estimates.estimated() || is_small(d) {
            self.measures.measure_compact(d)
        } else {
            self.measures.measure_linked(d, Link::none())
        }
    }

    /// The state `collapses` reached by replay from `base` (which is not past it).
    fn replayed(&self, base: &Snapshot, collapses: usize) -> Result<Decimator, BudgetError> {
        let mut d = base.decimator.clone();
        d.replay(&self.records[base.checkpoint.collapses..collapses])?;
        Ok(d)
    }

    /// The passing state `c` as a point to stand on, rebuilt by replay from the start (the
    /// start itself when there is none below).
    fn point_at(&self, c: Option<Checkpoint>) -> Result<Point, BudgetError> {
        match c.filter(|c| c.collapses > self.start.checkpoint.collapses) {
            Some(c) => {
                let d = self.replayed(&self.start, c.collapses)?;
                Ok(Point { snap: Snapshot { decimator: d, checkpoint: c }, exact: Exactness::of(&c, false) })
            }
            None => Ok(Point { snap: self.start.clone(), exact: Exactness::Start }),
        }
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
        simplify_with(m, &floor, &opts, &mut |_| {}, &|ms| ms.offset = offset).unwrap()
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
    fn on_a_coarse_mesh_estimates_choose_what_exact_values_choose() {
        // Fast mode is exact mode on coarse meshes: the same values, verdicts and output.
        let m = asteroid();
        let exact = run(&m, 0.03, 0.0, Estimates::Off);
        let estimated = run(&m, 0.03, 0.0, Estimates::On);
        check_boundary(&m, &estimated, 0.03);
        let values = |r: &BudgetResult| {
            r.checkpoints.iter().chain(&r.bisection).map(|c| (c.faces, c.passed, c.sidm)).collect::<Vec<_>>()
        };
        assert_eq!(values(&estimated), values(&exact));
        assert_eq!(estimated.sidm.map(f64::to_bits), exact.sidm.map(f64::to_bits));
        assert!(estimated.mesh == exact.mesh);
        assert!(estimated.checkpoints[1..].iter().any(|c| c.estimated));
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
