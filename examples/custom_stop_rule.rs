//! A stop rule of your own: stop decimating when the two-sided Hausdorff distance to the
//! source exceeds a budget, and keep the last state within it.
//!
//! The decimator (`sidm-qem`) calls a `StopRule` after every collapse and at checkpoints;
//! this one measures the geometric error with `sidm-spatial` at each checkpoint and keeps
//! a snapshot (a clone of the decimator) of the last state within the budget. The SIDM
//! budget of `sidm simplify --budget` is the same mechanism with a perceptual metric.
//!
//! ```sh
//! cargo run --release --example custom_stop_rule                  # demo mesh, 0.2 % of the diagonal
//! cargo run --release --example custom_stop_rule -- bunny.obj 0.001 out.obj
//! ```

use sidm::{Control, DecimateOptions, Decimator, Mesh, StateView, StopRule};
use sidm_spatial::{two_sided_error, ErrorOptions};

/// Stop once the Hausdorff distance (fraction of the source diagonal) exceeds `budget`.
struct HausdorffBudget<'a> {
    source: &'a Mesh,
    budget: f64,
    every: usize,
    /// The last state within the budget and its error.
    best: Option<(Decimator, f64)>,
}

impl StopRule for HausdorffBudget<'_> {
    fn checkpoint_every(&self) -> Option<usize> {
        Some(self.every)
    }

    fn at_checkpoint(&mut self, view: &StateView<'_>) -> Control {
        let current = view.decimator().to_mesh();
        // Fewer samples than a final measurement: this runs at every checkpoint.
        let opts = ErrorOptions { samples_per_face: 2.0, max_samples: 200_000, ..Default::default() };
        let err = two_sided_error(self.source, &current, &opts).expect("non-empty meshes").hausdorff_max;
        println!("{:>9} faces  Hausdorff {:.5}", view.face_count(), err);
        if err > self.budget {
            return Control::Stop;
        }
        self.best = Some((view.decimator().clone(), err));
        Control::Continue
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let source = match args.first() {
        Some(path) => sidm_io::load_mesh(std::path::Path::new(path))?.0,
        None => sidm_mesh::clean(sidm::shapes::demo())?.0,
    };
    let budget: f64 = args.get(1).map(|b| b.parse()).transpose()?.unwrap_or(0.002);
    let mut rule = HausdorffBudget { source: &source, budget, every: source.faces.len() / 20, best: None };
    // The floor: at most 99 % removed.
    let mut d = Decimator::new(&source, &DecimateOptions { ratio: 0.01, ..Default::default() })?;
    d.run(&mut rule);
    let (out, err) = match &rule.best {
        Some((best, err)) => (best.to_mesh(), *err),
        None => (source.clone(), 0.0),
    };
    println!("{} -> {} faces, Hausdorff {:.5} <= {budget}", source.faces.len(), out.faces.len(), err);
    if let Some(path) = args.get(2) {
        sidm_io::write_mesh(std::path::Path::new(path), &out)?;
    }
    Ok(())
}
