//! One run of the staged step (`staged::step`, each stage an outlined
//! function) for an instruction profile per stage:
//! `valgrind --tool=callgrind --toggle-collect=profile_window ...profile spec.json [steps]`
//! With `--cycles`, instead: the time stamp counter read between the stages
//! of many steps (`staged::step_timed`), cycles per link-step per stage.
//! The window starts after a relaxation and a warm-up at belt speed, so the
//! chain is running as in a timed run.
use camchain_core::record::Recorder;
use camchain_core::{staged, Data, Model, Simulation};

#[inline(never)]
fn stage_record(r: &mut Recorder, m: &Model, d: &Data) {
    r.after_step(m, d);
}

#[inline(never)]
fn profile_window(m: &Model, d: &mut Data, r: &mut Recorder, dt: f64, steps: u64) {
    for _ in 0..steps {
        assert!(staged::step(m, d, dt), "diverged: {:?}", d.status);
        stage_record(r, m, d);
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let model = Model::from_json(&std::fs::read_to_string(&args[0]).unwrap()).unwrap();
    let steps: u64 = args.get(1).map_or(2000, |s| s.parse().expect("steps"));
    let mut sim = Simulation::new(model, None, None);
    sim.relax(500.0, 20_000, 1e-5);
    sim.set_belt_velocity();
    sim.run(2000);
    let (m, dt) = (&sim.model, sim.dt);
    let mut d = sim.data.clone();
    if args.iter().any(|a| a == "--cycles") {
        // Per stage the median over the steps: robust to the preemptions of
        // a shared machine.
        let mut laps: Vec<[u64; 10]> = Vec::with_capacity(steps as usize);
        for _ in 0..steps {
            let mut cycles = [0u64; 10];
            assert!(staged::step_timed(m, &mut d, dt, &mut cycles));
            laps.push(cycles);
        }
        let n = m.n_links as f64;
        let mut total = 0.0;
        for (k, name) in staged::STAGES.iter().enumerate() {
            let mut c: Vec<u64> = laps.iter().map(|l| l[k]).collect();
            c.sort_unstable();
            let median = c[c.len() / 2] as f64 / n;
            total += median;
            println!("{name}: {median:.1} cycles per link-step (median)");
        }
        println!("total: {total:.1} cycles per link-step (sum of medians)");
        return;
    }
    // Sampled every 20 us, as `benchmarks/chain_drive.py` records.
    let mut recorder = Recorder::new((2e-5 / dt).round().max(1.0) as u64, 0.0);
    profile_window(m, &mut d, &mut recorder, dt, steps);
    println!(
        "links={} steps={steps} contacts={}",
        m.n_links,
        d.contacts.len()
    );
}
