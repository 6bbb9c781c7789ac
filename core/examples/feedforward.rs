//! Simulate every bending task with the feedforward (inverse-statics) input applied open loop
//! and write one CSV per task: time, state, reference state, rest lengths.
//!
//! `cargo run --release -p ultraspine-core --example feedforward -- OUT_DIR`

use std::error::Error;
use std::path::PathBuf;

use ultraspine_core::{ModelKind, Spine, Task, TaskName};

fn main() -> Result<(), Box<dyn Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "out".into()));
    std::fs::create_dir_all(&out)?;
    println!(
        "{:<14} {:>6} {:>10} {:>22} {:>22}",
        "task", "steps", "period_s", "top_rms_position_err_m", "top_final_position_err_m"
    );
    for name in TaskName::ALL {
        let task = Task::new(name, 3)?;
        let mut spine = Spine::with_state(task.params().clone(), task.initial_state())?;
        let ns = spine.model().n_states();
        let nu = spine.model().n_cables();
        let dof = spine.model().dof();
        let path = out.join(format!("{name}_feedforward.csv"));
        let mut w = csv::Writer::from_path(&path)?;
        let mut header = vec!["t".to_string()];
        header.extend((0..ns).map(|i| format!("x{i}")));
        header.extend((0..ns).map(|i| format!("ref{i}")));
        header.extend((0..nu).map(|j| format!("rest_length{j}")));
        w.write_record(&header)?;
        let top = 2 * dof * (spine.model().n_bodies() - 1);
        let pos: &[usize] = if name.model() == ModelKind::Spine2d {
            &[0, 1]
        } else {
            &[0, 1, 2]
        };
        let (mut sq, mut last) = (0.0, 0.0);
        for k in 0..task.steps() {
            let u = task.reference_input(k).to_vec();
            spine.control_step(&u)?;
            let reference = task.reference().state(k + 1);
            let mut row = vec![spine.time()];
            row.extend_from_slice(spine.state());
            row.extend_from_slice(reference);
            row.extend_from_slice(&u);
            w.write_record(row.iter().map(|v| format!("{v:.17e}")))?;
            let e2: f64 = pos
                .iter()
                .map(|&i| (spine.state()[top + i] - reference[top + i]).powi(2))
                .sum();
            sq += e2;
            last = e2.sqrt();
        }
        w.flush()?;
        let rms = (sq / task.steps() as f64).sqrt();
        println!(
            "{:<14} {:>6} {:>10.1e} {:>22.3e} {:>22.3e}",
            name.as_str(),
            task.steps(),
            task.control_period(),
            rms,
            last
        );
    }
    println!("wrote {}/<task>_feedforward.csv", out.display());
    Ok(())
}
