//! Issue 7: invariants of the decimator on random manifolds — closed procedural shapes
//! (icosphere, torus, asteroid) with random noise and a random global orientation, opened by
//! random cuts (a random edge-connected patch of faces removed).
//!
//! ```text
//! mesh   = shape(random size) + noise (up to 30 % of the mean edge) [+ all faces reversed]
//! mesh  -= k random patches (BFS from a random face over shared edges)  # open borders
//! d      = Decimator::new(mesh, ratio, preserve_boundary); d.run(Watch)
//! Watch  = after every collapse: replay the record on a mirror mesh and compare the
//!          normal of every face around the kept vertex with its normal before the collapse
//! assert: no face turned by more than 90° in any collapse (no flips), nor past the
//!         option's max_normal_turn_deg
//!         a manifold input stays manifold (no non-manifold edge or vertex)
//!         boundary loops never increase; Euler characteristic kept
//!         faces = target (±1) when reached_target, else the stop reason says why
//!         every index < vertex count; the mirror agrees with the output face count
//! ```

use proptest::prelude::*;
use sidm_mesh::{shapes, Mesh, Topology};
use sidm_qem::*;

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// xorshift64*: the only randomness besides proptest's own inputs.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

fn mean_edge(m: &Mesh) -> f64 {
    let mut s = 0.0;
    for f in &m.faces {
        let p = f.map(|v| m.positions[v as usize]);
        s += (0..3).map(|k| dot(sub(p[k], p[(k + 1) % 3]), sub(p[k], p[(k + 1) % 3])).sqrt()).sum::<f64>();
    }
    s / (3 * m.faces.len()) as f64
}

/// A closed shape with noise and a random orientation, then `cuts` removed patches.
fn random_manifold(shape: u8, size: u32, noise: f64, reverse: bool, cuts: usize, seed: u64) -> Mesh {
    let mut m = match shape % 3 {
        0 => shapes::icosphere(2 + size % 3, 1.0),
        1 => shapes::torus(1.0, 0.3 + 0.1 * (size % 3) as f64, 12 + 8 * size, 8 + 4 * size),
        _ => shapes::asteroid(3 + size % 2),
    };
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let h = noise * mean_edge(&m);
    for p in &mut m.positions {
        for x in p.iter_mut() {
            *x += h * (2.0 * rng.unit() - 1.0);
        }
    }
    if reverse {
        for f in &mut m.faces {
            f.swap(1, 2);
        }
    }
    for _ in 0..cuts {
        let topo = Topology::new(&m);
        let nf = m.faces.len();
        let size = 1 + rng.below((nf / 8).max(1));
        let mut cut = vec![false; nf];
        let mut queue = vec![rng.below(nf) as u32];
        let mut taken = 0;
        while let Some(f) = queue.pop() {
            if cut[f as usize] || taken >= size {
                continue;
            }
            cut[f as usize] = true;
            taken += 1;
            for k in 0..3 {
                let (a, b) = (m.faces[f as usize][k], m.faces[f as usize][(k + 1) % 3]);
                let e = topo.find_edge(a, b).unwrap();
                queue.extend(topo.edge_faces(e).iter().filter(|&&g| !cut[g as usize]));
            }
        }
        m.faces = m.faces.iter().zip(&cut).filter(|(_, &c)| !c).map(|(f, _)| *f).collect();
        if m.faces.len() < 8 {
            break;
        }
    }
    let (m, _) = sidm_mesh::clean(m).unwrap();
    m
}

/// The stop rule that checks every collapse on its own copy of the mesh.
struct Watch {
    positions: Vec<[f64; 3]>,
    faces: Vec<[u32; 3]>,
    alive: Vec<bool>,
    vertex_faces: Vec<Vec<u32>>,
    normals: Vec<[f64; 3]>,
    live: usize,
    worst_turn_cos: f64,
    bad_index: bool,
}

impl Watch {
    fn new(m: &Mesh) -> Self {
        let mut vertex_faces = vec![Vec::new(); m.positions.len()];
        for (f, t) in m.faces.iter().enumerate() {
            for &v in t {
                vertex_faces[v as usize].push(f as u32);
            }
        }
        let mut w = Watch {
            positions: m.positions.clone(),
            faces: m.faces.clone(),
            alive: vec![true; m.faces.len()],
            vertex_faces,
            normals: Vec::new(),
            live: m.faces.len(),
            worst_turn_cos: 1.0,
            bad_index: false,
        };
        w.normals = (0..m.faces.len()).map(|f| w.normal(f)).collect();
        w
    }
    fn normal(&self, f: usize) -> [f64; 3] {
        let p = self.faces[f].map(|v| self.positions[v as usize]);
        cross(sub(p[1], p[0]), sub(p[2], p[0]))
    }
}

impl StopRule for Watch {
    fn after_collapse(&mut self, e: &CollapseEvent) -> Control {
        let r = e.record;
        let n = self.positions.len() as u32;
        if r.kept >= n || r.removed >= n {
            self.bad_index = true;
            return Control::Stop;
        }
        for f in r.faces_removed {
            if f != u32::MAX {
                if !self.alive[f as usize] {
                    self.bad_index = true;
                }
                self.alive[f as usize] = false;
                self.live -= 1;
            }
        }
        self.positions[r.kept as usize] = r.position;
        let moved = std::mem::take(&mut self.vertex_faces[r.removed as usize]);
        for f in moved {
            if self.alive[f as usize] {
                for v in &mut self.faces[f as usize] {
                    if *v == r.removed {
                        *v = r.kept;
                    }
                }
                self.vertex_faces[r.kept as usize].push(f);
            }
        }
        self.vertex_faces[r.kept as usize].retain(|&f| self.alive[f as usize]);
        self.vertex_faces[r.kept as usize].dedup();
        for i in 0..self.vertex_faces[r.kept as usize].len() {
            let f = self.vertex_faces[r.kept as usize][i] as usize;
            let (before, after) = (self.normals[f], self.normal(f));
            let (lb, la) = (dot(before, before).sqrt(), dot(after, after).sqrt());
            if lb > 1e-12 * lb.max(1.0) && la > 0.0 {
                self.worst_turn_cos = self.worst_turn_cos.min(dot(before, after) / (lb * la));
            }
            self.normals[f] = after;
        }
        assert_eq!(self.live, e.faces, "the mirror and the decimator count the same live faces");
        Control::Continue
    }
}

struct Shape {
    manifold: bool,
    loops: usize,
    euler: i64,
}

fn shape_of(m: &Mesh) -> Shape {
    let t = Topology::new(m);
    let used = m.used_vertices().iter().filter(|&&u| u).count() as i64;
    Shape {
        manifold: t.non_manifold_edge_count() == 0 && t.non_manifold_vertices(m).is_empty(),
        loops: t.boundary_loops(m).len(),
        euler: used - t.edges.len() as i64 + m.faces.len() as i64,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn issue_7_random_manifolds_keep_their_invariants(
        shape in 0u8..3,
        size in 0u32..4,
        noise in 0.0f64..0.3,
        reverse in proptest::bool::ANY,
        cuts in 0usize..4,
        seed in 0u64..1_000_000,
        ratio in 0.02f64..0.9,
        preserve_boundary in proptest::bool::ANY,
    ) {
        let m = random_manifold(shape, size, noise, reverse, cuts, seed);
        prop_assume!(m.faces.len() >= 8);
        let before = shape_of(&m);
        let opts = DecimateOptions { ratio, preserve_boundary, ..Default::default() };
        let mut d = Decimator::new(&m, &opts).unwrap();
        let mut watch = Watch::new(&m);
        d.run(&mut watch);
        let out = d.to_decimated();
        let o = &out.mesh;

        prop_assert!(!watch.bad_index, "a collapse record names a dead face or a vertex past the end");
        prop_assert!(watch.worst_turn_cos >= 0.0, "a face flipped: cos of its turn {}", watch.worst_turn_cos);
        // ... and no collapse turned a face past the option's limit (45° by default)
        let limit = opts.max_normal_turn_deg.to_radians().cos();
        prop_assert!(watch.worst_turn_cos >= limit - 1e-9, "a face turned by {:.2}°", watch.worst_turn_cos.acos().to_degrees());
        prop_assert_eq!(watch.live, o.faces.len());
        let n = o.positions.len() as u32;
        prop_assert!(o.faces.iter().flatten().all(|&i| i < n), "index past the {} vertices", n);
        prop_assert!(o.faces.iter().all(|f| f[0] != f[1] && f[1] != f[2] && f[0] != f[2]));

        let after = shape_of(o);
        if before.manifold {
            prop_assert!(after.manifold, "a manifold input became non-manifold");
            prop_assert_eq!(after.euler, before.euler, "Euler characteristic changed");
        }
        prop_assert!(after.loops <= before.loops, "boundary loops {} -> {}", before.loops, after.loops);

        let target = out.stats.target_faces;
        if out.stats.reached_target {
            prop_assert!(o.faces.len() <= target && o.faces.len() + 1 >= target,
                "{} faces for a target of {}", o.faces.len(), target);
        } else {
            prop_assert_eq!(out.stats.reason, StopReason::NoValidCollapse);
            prop_assert!(o.faces.len() > target);
        }
    }
}
