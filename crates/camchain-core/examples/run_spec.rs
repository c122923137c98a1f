//! Run a model spec (JSON file) for a number of steps and print the speed:
//! `cargo run --release --example run_spec -- spec.json [steps]`.

use camchain_core::{Model, Simulation};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let text = std::fs::read_to_string(&args[1]).expect("spec file");
    let steps: u64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(50_000);
    let model = Model::from_json(&text).expect("valid spec");
    let n = model.n_links;
    let mut sim = Simulation::new(model, None, None);
    sim.relax(500.0, 20_000, 1e-3);
    sim.set_belt_velocity();
    sim.set_recording(13, 0.0);
    let t0 = Instant::now();
    let done = sim.run(steps);
    let wall = t0.elapsed().as_secs_f64();
    let simulated = done as f64 * sim.dt;
    println!(
        "{done} steps of {:.3e} s, {:.1} ns per link-step, real-time factor {:.3}",
        sim.dt,
        wall * 1e9 / (done as f64 * n as f64),
        simulated / wall
    );
    println!("{:?}", sim.data.status);
}
