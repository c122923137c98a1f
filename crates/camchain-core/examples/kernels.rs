//! The kernel variants of issue 10 (`reference::VARIANTS`, from the kernel
//! before the speed work to today's, one change at a time) side by side in
//! one run: the same relaxed start, rounds of steps alternating between the
//! variants, each timed by the thread's own CPU clock, and every state bit
//! compared after each round. Each variant's figure is the median over its
//! rounds: on a shared machine a few rounds run slow (a neighbour on the
//! sibling hyperthread, a cold cache after a preemption), and the median
//! leaves them out where a sum would not.
//! `cargo run --release --features reference --example kernels -- spec.json... [--steps N]`
use camchain_core::{reference, Data, Model, Simulation};

#[repr(C)]
struct Timespec {
    sec: i64,
    nsec: i64,
}

extern "C" {
    fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
}

/// CPU time of this thread [ns] (Linux CLOCK_THREAD_CPUTIME_ID, exact to the
/// call, unlike the scheduler's accounting in /proc that lags by a tick).
fn thread_cpu_ns() -> u64 {
    let mut ts = Timespec { sec: 0, nsec: 0 };
    // SAFETY: a valid pointer to a timespec; clock 3 is the thread's CPU clock.
    let rc = unsafe { clock_gettime(3, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime");
    ts.sec as u64 * 1_000_000_000 + ts.nsec as u64
}

/// Equal to the last bit (so -0.0 differs from 0.0 and NaN from nothing).
fn same(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn equal_states(a: &Data, b: &Data) -> bool {
    same(&a.q, &b.q) && same(&a.v, &b.v) && same(&a.f, &b.f) && same(&a.tension, &b.tension)
}

fn run(m: &Model, d: &mut Data, dt: f64, steps: u64, step: reference::Step) -> u64 {
    let start = thread_cpu_ns();
    for _ in 0..steps {
        assert!(step(m, d, dt), "diverged: {:?}", d.status);
    }
    thread_cpu_ns() - start
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let steps: u64 = match args.iter().position(|a| a == "--steps") {
        Some(i) => args[i + 1].parse().expect("--steps N"),
        None => 20_000,
    };
    let files = args.iter().filter(|a| a.ends_with(".json"));
    let variants = reference::VARIANTS;
    for file in files {
        let model = Model::from_json(&std::fs::read_to_string(file).unwrap()).unwrap();
        let n = model.n_links as f64;
        let mut sim = Simulation::new(model, None, None);
        sim.relax(500.0, 2000, 1e-3);
        sim.set_belt_velocity();
        let (m, dt) = (&sim.model, sim.dt);
        let mut states: Vec<Data> = variants.iter().map(|_| sim.data.clone()).collect();
        for d in &mut states {
            camchain_core::integrate::prepare(m, d);
        }
        let mut times = vec![Vec::new(); variants.len()];
        // Short rounds (100 steps, under a millisecond), many of them.
        let rounds = (steps / 100).max(1);
        for _ in 0..rounds {
            for ((_, step), (d, t)) in variants.iter().zip(states.iter_mut().zip(&mut times)) {
                t.push(run(m, d, dt, steps / rounds, *step));
            }
            assert!(
                states.iter().all(|d| equal_states(d, &states[0])),
                "{file}: the kernels' states differ"
            );
        }
        let times: Vec<u64> = times
            .into_iter()
            .map(|mut t| {
                t.sort_unstable();
                t[t.len() / 2]
            })
            .collect();
        let per = |t: u64| t as f64 / ((steps / rounds) as f64 * n);
        println!(
            "{file}: {n} links, {} steps, states bit-identical",
            steps / rounds * rounds
        );
        for (k, ((name, _), &t)) in variants.iter().zip(&times).enumerate() {
            let gain = if k == 0 {
                String::new()
            } else {
                format!(
                    ", {:.3}x the one before, {:.3}x the reference",
                    times[k - 1] as f64 / t as f64,
                    times[0] as f64 / t as f64
                )
            };
            println!("  {name}: {:.2} ns per link-step{gain}", per(t));
        }
    }
}
