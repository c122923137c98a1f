//! What a run records. States (positions, speeds) are sampled; forces and
//! torques are averaged over each sample interval, an anti-alias filter
//! against the contact and bushing chatter far above any sampled frequency.

use crate::data::Data;

#[derive(Clone, Debug, Default)]
pub struct Recorder {
    /// Steps per sample.
    pub every: u64,
    /// Samples are kept from this time on [s].
    pub start_time: f64,
    count: u64,
    acc_tension: Vec<f64>,
    acc_sp_chain: Vec<f64>,
    acc_sp_load: Vec<f64>,
    acc_g_force: Vec<f64>,
    acc_pl_force: Vec<f64>,

    pub time: Vec<f64>,
    /// Row-major [sample][joint].
    pub tension: Vec<f64>,
    /// Row-major [sample][link]: link centres.
    pub link_x: Vec<f64>,
    pub link_y: Vec<f64>,
    /// Row-major [sample][sprocket].
    pub sp_angle: Vec<f64>,
    pub sp_omega: Vec<f64>,
    pub sp_chain_torque: Vec<f64>,
    pub sp_load_torque: Vec<f64>,
    pub sp_slide: Vec<f64>,
    /// Row-major [sample][guide].
    pub g_angle: Vec<f64>,
    pub g_force: Vec<f64>,
    /// Row-major [sample][tensioner].
    pub pl_x: Vec<f64>,
    pub pl_v: Vec<f64>,
    pub pl_force: Vec<f64>,
}

fn accumulate(acc: &mut Vec<f64>, v: &[f64]) {
    if acc.len() != v.len() {
        *acc = vec![0.0; v.len()];
    }
    for (a, x) in acc.iter_mut().zip(v) {
        *a += x;
    }
}

fn flush(acc: &mut [f64], n: f64, out: &mut Vec<f64>) {
    for a in acc.iter_mut() {
        out.push(*a / n);
        *a = 0.0;
    }
}

impl Recorder {
    pub fn new(every: u64, start_time: f64) -> Recorder {
        Recorder {
            every: every.max(1),
            start_time,
            ..Default::default()
        }
    }

    pub fn n_samples(&self) -> usize {
        self.time.len()
    }

    /// Call after every step.
    pub fn after_step(&mut self, d: &Data) {
        accumulate(&mut self.acc_tension, &d.tension);
        accumulate(&mut self.acc_sp_chain, &d.sp_chain_torque);
        accumulate(&mut self.acc_sp_load, &d.sp_load_torque);
        accumulate(&mut self.acc_g_force, &d.g_normal_force);
        accumulate(&mut self.acc_pl_force, &d.pl_force);
        self.count += 1;
        if self.count < self.every {
            return;
        }
        let n = self.count as f64;
        self.count = 0;
        if d.time + 1e-12 < self.start_time {
            for acc in [
                &mut self.acc_tension,
                &mut self.acc_sp_chain,
                &mut self.acc_sp_load,
                &mut self.acc_g_force,
                &mut self.acc_pl_force,
            ] {
                acc.iter_mut().for_each(|a| *a = 0.0);
            }
            return;
        }
        self.time.push(d.time);
        flush(&mut self.acc_tension, n, &mut self.tension);
        flush(&mut self.acc_sp_chain, n, &mut self.sp_chain_torque);
        flush(&mut self.acc_sp_load, n, &mut self.sp_load_torque);
        flush(&mut self.acc_g_force, n, &mut self.g_force);
        flush(&mut self.acc_pl_force, n, &mut self.pl_force);
        self.link_x.extend_from_slice(&d.x);
        self.link_y.extend_from_slice(&d.y);
        self.sp_angle.extend_from_slice(&d.sp_angle);
        self.sp_omega.extend_from_slice(&d.sp_omega);
        self.sp_slide.extend_from_slice(&d.sp_slide);
        self.g_angle.extend_from_slice(&d.g_angle);
        self.pl_x.extend_from_slice(&d.pl_x);
        self.pl_v.extend_from_slice(&d.pl_v);
    }
}
