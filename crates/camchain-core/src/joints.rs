//! The pin-joint stage: the radial bushing of every joint, its rotational
//! stiffness, damping and pin friction, and the link force sums they start.
//!
//! Two passes of plain loops. Per joint: the pin offsets (branch-free, so
//! their square roots and divisions run two at a time), the bushing law with
//! what the joint adds to the rear pin of its link ahead and to the front pin
//! of its link behind (force and torque) and its tension, and the turning
//! torques (branch-free too). Then per link: gravity plus those terms, summed
//! in the order of the joint loop this replaced (joint b, then b+1; the last
//! link of a closed loop meets joint 0 before its own rear joint), so every
//! bit of the sums is as it was. A subtraction is stored as the addition of
//! the negated term (exact in IEEE arithmetic), and a term that does not
//! exist as -0.0, which leaves any sum as it is.

use crate::data::{Data, Extremes, JointTerms};
use crate::forces::bushing;
use crate::model::Model;
use crate::state::links_mut;

/// What the joint pass reads: pins, their velocities, link axes and spins.
struct Views<'a> {
    front: &'a [[f64; 2]],
    front_v: &'a [[f64; 2]],
    rear: &'a [[f64; 2]],
    rear_v: &'a [[f64; 2]],
    cs: &'a [f64],
    sn: &'a [f64],
    ws: &'a [f64],
    angle: &'a [f64],
}

/// Length of the offset from the rear pin `pb` of a joint to the pin point
/// `pa` behind it, and its direction (no direction for coincident pins:
/// `radial` does not look at it then). Branch-free, so the pass over all
/// joints runs two at a time.
#[inline(always)]
fn offset(pa: [f64; 2], pb: [f64; 2]) -> [f64; 3] {
    let dx = pa[0] - pb[0];
    let dy = pa[1] - pb[1];
    let r = (dx * dx + dy * dy).sqrt();
    let inv = 1.0 / r;
    [r, dx * inv, dy * inv]
}

/// Radial bushing of joint b, pin offset `[r, ux, uy]` from `offset`, the
/// pin behind moving at `va` on a body with axis (`ca`, `sa`), the rear pin
/// of link b (axis `cb`, `sb`) at `vb`: the terms on both links (the torque
/// on the body behind about link a's centre) and the joint's tension. Coincident pins have no direction and no force: nothing
/// reaches b, a zero force is taken off a (as the joint loop did).
#[inline(always)]
fn radial(
    m: &Model,
    [r, ux, uy]: [f64; 3],
    (va, vb): ([f64; 2], [f64; 2]),
    (ca, sa): (f64, f64),
    (cb, sb): (f64, f64),
    b: usize,
    extremes: &mut Extremes,
) -> (JointTerms, f64) {
    let hp = m.half_pitch;
    let (ax, ay) = (hp * ca, hp * sa);
    if r < 1e-15 {
        let (fx, fy) = (0.0, 0.0);
        let front = [-fx, -fy, -(ax * fy - ay * fx)];
        return (
            JointTerms {
                rear: [-0.0; 3],
                front,
            },
            0.0,
        );
    }
    let r_dot = (va[0] - vb[0]) * ux + (va[1] - vb[1]) * uy;
    let f = bushing::radial_force(&m.bushing, r, r_dot);
    let stretch = r - m.bushing.clearance;
    if stretch > extremes.max_stretch {
        extremes.max_stretch = stretch;
        extremes.max_stretch_joint = b;
    }
    // The pin of a pressed forward in the bush of b: a compressed joint,
    // reported as negative tension.
    let tension = if ux * cb + uy * sb > 0.0 { -f } else { f };
    let (fx, fy) = (f * ux, f * uy);
    // Rear pin sits at -half pitch along link b.
    let (bx, by) = (hp * cb, hp * sb);
    let terms = JointTerms {
        rear: [fx, fy, -bx * fy + by * fx],
        front: [-fx, -fy, -(ax * fy - ay * fx)],
    };
    (terms, tension)
}

/// Rotational stiffness, damping and pin friction of the joint between
/// links a and b carrying `tension`: the torque on b and its negation on a.
#[inline(always)]
fn turning(
    m: &Model,
    v: &Views,
    a: usize,
    b: usize,
    tension: f64,
    anchor: Option<&mut f64>,
) -> [f64; 2] {
    let (kr, cr) = (m.bushing.rot_stiffness, m.bushing.rot_damping);
    // sin of the relative angle: a potential k (1 - cos), no wrap-around.
    let s = v.cs[a] * v.sn[b] - v.sn[a] * v.cs[b];
    let w_rel = v.ws[b] - v.ws[a];
    let mut t = -kr * s - cr * w_rel;
    if let Some(anchor) = anchor {
        t += bushing::pin_friction(&m.bushing, tension, v.angle[b] - v.angle[a], anchor);
    }
    [t, -t]
}

/// Pass 1: per joint its terms, turning torques and tension. Without
/// rotational terms in the bushing the turning torques stay -0.0.
#[inline(always)]
fn joint_pass(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let Data {
        ref q,
        ref v,
        ref cs,
        ref sn,
        ref pins,
        ref mut tension,
        ref mut joint_axis,
        ref mut joint_terms,
        ref mut joint_turn,
        ref mut extremes,
        ref mut pin_anchor,
        frictionless,
        ..
    } = *d;
    let views = Views {
        front: &pins.front[..n],
        front_v: &pins.front_v[..n],
        rear: &pins.rear[..n],
        rear_v: &pins.rear_v[..n],
        cs: &cs[..n],
        sn: &sn[..n],
        ws: &v[m.layout.link_angle.clone()],
        angle: &q[m.layout.link_angle.clone()],
    };
    let anchors = &mut pin_anchor[..n];
    let v = &views;
    let (tension, terms, turns) = (
        &mut tension[..n],
        &mut joint_terms[..n],
        &mut joint_turn[..n],
    );
    let friction = m.bushing.pin_friction > 0.0 && m.bushing.pin_radius > 0.0 && !frictionless;
    let turns_on = m.bushing.rot_stiffness > 0.0 || m.bushing.rot_damping > 0.0 || friction;
    let axes = &mut joint_axis[..n];
    if m.closed {
        axes[0] = offset(v.front[n - 1], v.rear[0]);
    }
    for ((axis, pa), pb) in axes[1..].iter_mut().zip(v.front).zip(&v.rear[1..]) {
        *axis = offset(*pa, *pb);
    }
    if m.closed {
        let (va, vb) = (v.front_v[n - 1], v.rear_v[0]);
        let (ca, cb) = ((v.cs[n - 1], v.sn[n - 1]), (v.cs[0], v.sn[0]));
        (terms[0], tension[0]) = radial(m, axes[0], (va, vb), ca, cb, 0, extremes);
    }
    // Joints 1.. as pairs (link behind, link ahead) of shifted views.
    let (va, vb) = (&v.front_v[..n - 1], &v.rear_v[1..]);
    let (ca, sa, cb, sb) = (&v.cs[..n - 1], &v.sn[..n - 1], &v.cs[1..], &v.sn[1..]);
    for k in 0..n - 1 {
        let b = k + 1;
        let (t, f) = radial(
            m,
            axes[b],
            (va[k], vb[k]),
            (ca[k], sa[k]),
            (cb[k], sb[k]),
            b,
            extremes,
        );
        (terms[b], tension[b]) = (t, f);
    }
    if turns_on {
        if m.closed {
            turns[0] = turning(
                m,
                v,
                n - 1,
                0,
                tension[0],
                friction.then_some(&mut anchors[0]),
            );
        }
        for b in 1..n {
            turns[b] = turning(
                m,
                v,
                b - 1,
                b,
                tension[b],
                friction.then_some(&mut anchors[b]),
            );
        }
    }
    if !m.closed {
        // Joint 0 of a strand: its anchor (after the loop, as before), or none.
        (terms[0], tension[0]) = match m.anchor {
            Some(p) => {
                let axis = offset(p, v.rear[0]);
                let c0 = (v.cs[0], v.sn[0]);
                let (mut t, f) = radial(m, axis, ([0.0, 0.0], v.rear_v[0]), c0, c0, 0, extremes);
                t.front = [-0.0; 3];
                (t, f)
            }
            None => (JointTerms::NONE, 0.0),
        };
    }
}

/// Pass 2: per link, gravity plus the terms of its two joints, in the order
/// of the joint loop (radial terms of both joints, then the turning terms).
#[inline(always)]
fn sum_pass(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let (gx, gy) = (m.gravity[0] * m.link_mass, m.gravity[1] * m.link_mass);
    let (fx, fy, tq, _) = links_mut(&m.layout, &mut d.f);
    let (fx, fy, tq) = (&mut fx[..n], &mut fy[..n], &mut tq[..n]);
    let (terms, turns) = (&d.joint_terms[..n], &d.joint_turn[..n]);
    // Link i: its rear joint i, then its front joint i + 1.
    for i in 1..n - 1 {
        let (r, f) = (&terms[i].rear, &terms[i + 1].front);
        fx[i] = gx + r[0] + f[0];
        fy[i] = gy + r[1] + f[1];
        tq[i] = 0.0 + r[2] + f[2] + turns[i][0] + turns[i + 1][1];
    }
    let last = n - 1;
    if m.closed {
        let (r, f) = (&terms[0].rear, &terms[1].front);
        fx[0] = gx + r[0] + f[0];
        fy[0] = gy + r[1] + f[1];
        tq[0] = 0.0 + r[2] + f[2] + turns[0][0] + turns[1][1];
        // Joint 0 comes first in the loop: its reaction before the rear joint.
        let (f, r) = (&terms[0].front, &terms[last].rear);
        fx[last] = gx + f[0] + r[0];
        fy[last] = gy + f[1] + r[1];
        tq[last] = 0.0 + f[2] + r[2] + turns[0][1] + turns[last][0];
    } else {
        // A strand: link 0 meets joint 1 first, its anchor afterwards; the
        // last link its rear joint, then the end force. No turning terms at
        // joint 0 or past the end.
        let e = m.end_force;
        let hp = m.half_pitch;
        let (ax, ay) = (hp * d.cs[last], hp * d.sn[last]);
        let end = [e[0], e[1], ax * e[1] - ay * e[0]];
        let a = &terms[0].rear;
        if n == 1 {
            fx[0] = gx + a[0] + end[0];
            fy[0] = gy + a[1] + end[1];
            tq[0] = 0.0 + a[2] + end[2];
            return;
        }
        let f = &terms[1].front;
        fx[0] = gx + f[0] + a[0];
        fy[0] = gy + f[1] + a[1];
        tq[0] = 0.0 + f[2] + a[2] + turns[1][1];
        let r = &terms[last].rear;
        fx[last] = gx + r[0] + end[0];
        fy[last] = gy + r[1] + end[1];
        tq[last] = 0.0 + r[2] + end[2] + turns[last][0];
    }
}

/// The bushing stage: joint forces and tensions, and the link force sums
/// (gravity and joints) that the contacts add to.
#[inline(never)]
pub(crate) fn bushings(m: &Model, d: &mut Data) {
    joint_pass(m, d);
    sum_pass(m, d);
}
