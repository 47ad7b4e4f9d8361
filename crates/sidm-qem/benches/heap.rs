//! Queue micro-benchmark on a decimation-like workload: 1M keys, then 300k rounds of
//! "pop the minimum, remove 2 keys, re-key 8" (what a collapse does to its neighbourhood).
//! Compares the hand-rolled indexed 4-ary heap used by the decimator with the
//! `priority-queue` crate (SipHash and an identity hasher). All pop the same sequence,
//! ties broken by key. Run: `cargo bench -p sidm-qem --bench heap`.

use priority_queue::PriorityQueue;
use sidm_qem::heap::IndexedHeap;
use std::cmp::Reverse;
use std::hash::{BuildHasherDefault, Hasher};

const KEYS: usize = 1_000_000;
const ROUNDS: usize = 300_000;

struct Workload {
    initial: Vec<(f32, u32)>,
    /// Per round: 2 keys to remove, 8 (key, priority) to set.
    removes: Vec<[u32; 2]>,
    sets: Vec<[(u32, f32); 8]>,
}

fn workload() -> Workload {
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    let cost = |x: u64| ((x >> 11) as f64 / (1u64 << 53) as f64) as f32;
    let initial = (0..KEYS as u32).map(|k| (cost(rnd()), k)).collect();
    let removes = (0..ROUNDS).map(|_| [(rnd() % KEYS as u64) as u32, (rnd() % KEYS as u64) as u32]).collect();
    let sets =
        (0..ROUNDS).map(|_| std::array::from_fn(|_| ((rnd() % KEYS as u64) as u32, cost(rnd())))).collect();
    Workload { initial, removes, sets }
}

fn run_indexed(w: &Workload) -> u64 {
    let mut h = IndexedHeap::from_items(KEYS, w.initial.clone());
    let mut check = 0u64;
    for r in 0..ROUNDS {
        if let Some((_, k)) = h.pop() {
            check = check.wrapping_mul(31).wrapping_add(k as u64);
        }
        for &k in &w.removes[r] {
            h.remove(k);
        }
        for &(k, p) in &w.sets[r] {
            h.set(k, p);
        }
    }
    check
}

#[derive(Default)]
struct Identity(u64);
impl Hasher for Identity {
    fn finish(&self) -> u64 {
        self.0.wrapping_mul(0x9E37_79B9_7F4A_7C15)
    }
    fn write(&mut self, _: &[u8]) {
        unreachable!("only u32 keys are hashed")
    }
    fn write_u32(&mut self, x: u32) {
        self.0 = x as u64;
    }
}

/// Priority for the crate's max-queue: non-negative float bits order like the floats.
fn prio(p: f32, k: u32) -> Reverse<(u32, u32)> {
    Reverse((p.to_bits(), k))
}

fn run_crate<S: std::hash::BuildHasher + Default>(w: &Workload) -> u64 {
    let mut h: PriorityQueue<u32, Reverse<(u32, u32)>, S> =
        PriorityQueue::with_capacity_and_default_hasher(KEYS);
    for &(p, k) in &w.initial {
        h.push(k, prio(p, k));
    }
    let mut check = 0u64;
    for r in 0..ROUNDS {
        if let Some((k, _)) = h.pop() {
            check = check.wrapping_mul(31).wrapping_add(k as u64);
        }
        for &k in &w.removes[r] {
            h.remove(&k);
        }
        for &(k, p) in &w.sets[r] {
            h.push(k, prio(p, k));
        }
    }
    check
}

fn main() {
    let w = workload();
    // Same pop sequence in all implementations.
    let a = run_indexed(&w);
    assert_eq!(a, run_crate::<BuildHasherDefault<Identity>>(&w));
    divan::main();
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn indexed_4ary_heap(b: divan::Bencher) {
    let w = workload();
    b.bench(|| run_indexed(divan::black_box(&w)));
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn priority_queue_identity_hash(b: divan::Bencher) {
    let w = workload();
    b.bench(|| run_crate::<BuildHasherDefault<Identity>>(divan::black_box(&w)));
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn priority_queue_siphash(b: divan::Bencher) {
    let w = workload();
    b.bench(|| run_crate::<std::collections::hash_map::RandomState>(divan::black_box(&w)));
}
