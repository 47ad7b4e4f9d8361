//! The stop-rule hook, checkpoints, dirty sets, snapshots and replay (issue 3, for SPEC §5).
mod common;

use common::jitter;
use sidm_mesh::shapes;
use sidm_qem::*;

/// Records checkpoints, snapshots the decimator at the first one, stops after a count.
struct Probe {
    every: usize,
    stop_after: Option<usize>,
    checkpoints: Vec<(usize, usize, Vec<u32>)>,
    snapshot: Option<Decimator>,
    events: usize,
}

impl StopRule for Probe {
    fn checkpoint_every(&self) -> Option<usize> {
        Some(self.every)
    }
    fn after_collapse(&mut self, e: &CollapseEvent) -> Control {
        self.events += 1;
        assert_eq!(e.index + 1, self.events);
        if self.stop_after == Some(e.index + 1) {
            Control::Stop
        } else {
            Control::Continue
        }
    }
    fn at_checkpoint(&mut self, view: &StateView<'_>) -> Control {
        let live = view.live_faces().count();
        assert_eq!(live, view.face_count());
        // Live faces use only live vertices.
        assert!(view.live_faces().all(|f| f.iter().all(|&v| view.is_alive(v))));
        assert!(view.dirty().windows(2).all(|w| w[0] < w[1]));
        if self.snapshot.is_none() {
            self.snapshot = Some(view.decimator().clone());
        }
        self.checkpoints.push((view.face_count(), view.collapses(), view.dirty().to_vec()));
        Control::Continue
    }
}

fn probe(every: usize, stop_after: Option<usize>) -> Probe {
    Probe { every, stop_after, checkpoints: Vec::new(), snapshot: None, events: 0 }
}

fn mesh() -> sidm_mesh::Mesh {
    let mut m = shapes::torus(1.0, 0.4, 40, 20);
    jitter(&mut m, 1e-3);
    m
}

#[test]
fn checkpoints_fall_every_n_faces_and_dirty_sets_cover_the_changes() {
    let m = mesh();
    let o = DecimateOptions { ratio: 0.2, ..Default::default() };
    let mut d = Decimator::new(&m, &o).unwrap();
    let mut before = d.clone();
    let mut p = probe(160, None);
    d.run(&mut p);
    assert_eq!(d.stats().reason, StopReason::TargetReached);
    let n = m.faces.len();
    assert!(p.checkpoints.len() >= (n - d.face_count()) / 160 - 1);
    for (i, (faces, _, _)) in p.checkpoints.iter().enumerate() {
        let grid = n - 160 * (i + 1);
        assert!(*faces <= grid && *faces + 2 > grid, "checkpoint {i} at {faces}, grid {grid}");
    }
    // Replaying the first checkpoint's collapses reproduces exactly its dirty set.
    let (_, collapses, dirty) = &p.checkpoints[0];
    let o2 = DecimateOptions { record_collapses: true, ..o.clone() };
    let mut rec = Decimator::new(&m, &o2).unwrap();
    rec.run(&mut probe(1_000_000, Some(*collapses)));
    before.reset_dirty();
    before.replay(rec.records()).unwrap();
    let mut got = before.dirty().to_vec();
    got.sort_unstable();
    assert_eq!(&got, dirty);
    // Every vertex whose position or 1-ring changed is in the dirty set.
    let start = Decimator::new(&m, &o).unwrap();
    for v in 0..m.positions.len() as u32 {
        let moved = start.positions()[v as usize] != before.positions()[v as usize];
        let ring = |d: &Decimator| {
            let mut f: Vec<[u32; 3]> = d.vertex_faces(v).map(|f| d.faces()[f as usize]).collect();
            f.sort_unstable();
            f
        };
        let changed = moved || ring(&start) != ring(&before) || !before.is_alive(v);
        if changed {
            assert!(dirty.binary_search(&v).is_ok(), "vertex {v} changed but is not dirty");
        }
    }
}

#[test]
fn snapshot_plus_replay_equals_running_on() {
    let m = mesh();
    let o = DecimateOptions { ratio: 0.1, record_collapses: true, ..Default::default() };
    let mut full = Decimator::new(&m, &o).unwrap();
    let mut p = probe(300, None);
    full.run(&mut p);
    let snap = p.snapshot.take().expect("a checkpoint happened");
    let s0 = snap.collapses();
    let records = full.records();
    for k in [0usize, 1, 17, 250, records.len() - s0] {
        // Reference: a fresh run stopped after s0 + k collapses.
        let mut reference = Decimator::new(&m, &o).unwrap();
        if s0 + k > 0 {
            reference.run(&mut probe(1_000_000, Some(s0 + k)));
        }
        let mut replayed = snap.clone();
        replayed.replay(&records[s0..s0 + k]).unwrap();
        let (a, b) = (reference.to_decimated(), replayed.to_decimated());
        assert_eq!(a.mesh, b.mesh, "k = {k}");
        assert_eq!(a.vertex_birth, b.vertex_birth);
        assert_eq!(a.face_birth, b.face_birth);
        assert_eq!(reference.positions(), replayed.positions());
        assert_eq!(reference.collapses(), replayed.collapses());
    }
    // Records from elsewhere do not apply.
    let mut fresh = Decimator::new(&m, &o).unwrap();
    let bad = CollapseRecord { kept: 0, removed: 500, position: [0.0; 3], faces_removed: [0, u32::MAX] };
    assert!(matches!(fresh.replay(&[bad]), Err(QemError::ReplayMismatch { .. })));
}

#[test]
fn rule_stop_and_resume() {
    let m = mesh();
    let o = DecimateOptions { ratio: 0.25, ..Default::default() };
    let mut d = Decimator::new(&m, &o).unwrap();
    d.run(&mut probe(1_000_000, Some(100)));
    assert_eq!(d.stats().reason, StopReason::RuleStopped);
    assert_eq!(d.collapses(), 100);
    assert!(!d.stats().reached_target);
    // Resuming with the default rule gives the same result as one uninterrupted run.
    d.run(&mut TargetOnly);
    let once = decimate(&m, &o).unwrap();
    assert_eq!(d.to_decimated().mesh, once.mesh);
    assert_eq!(d.stats().reason, StopReason::TargetReached);
    // Lowering the target continues further.
    d.set_target(200).unwrap();
    d.run(&mut TargetOnly);
    assert!(d.face_count() <= 200);
}

#[test]
fn a_run_resumed_on_its_schedule_sees_the_checkpoints_of_one_run() {
    let m = mesh();
    let o = DecimateOptions { ratio: 0.2, ..Default::default() };
    let every = 157;
    let mut whole = Decimator::new(&m, &o).unwrap();
    let mut p = probe(every, None);
    whole.run(&mut p);

    let mut split = Decimator::new(&m, &o).unwrap();
    let origin = split.face_count();
    split.run_scheduled(&mut FirstCheckpoint(every), origin);
    assert_eq!(split.stats().reason, StopReason::RuleStopped);
    let first = (split.face_count(), split.collapses());
    let mut q = probe(every, None);
    q.events = split.collapses();
    split.run_scheduled(&mut q, origin);
    // The first checkpoint is the state the first part stopped at; the rest match.
    let seen: Vec<(usize, usize)> = p.checkpoints.iter().map(|c| (c.0, c.1)).collect();
    let resumed: Vec<(usize, usize)> = q.checkpoints.iter().map(|c| (c.0, c.1)).collect();
    assert_eq!(seen[0], first);
    assert_eq!(&seen[1..], &resumed[..]);
    assert_eq!(whole.to_decimated().mesh, split.to_decimated().mesh);
    // Resumed with the face count as origin (plain `run`), the schedule moves.
    let mut other = Decimator::new(&m, &o).unwrap();
    other.run_scheduled(&mut FirstCheckpoint(every), origin);
    let mut r = probe(every, None);
    r.events = other.collapses();
    other.run(&mut r);
    assert_ne!(r.checkpoints.iter().map(|c| (c.0, c.1)).collect::<Vec<_>>(), &seen[1..]);
}
