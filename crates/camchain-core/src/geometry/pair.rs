//! Contact pairs between straight segments, circles and arcs.

use super::vec2::{add, dot, scale, sub};
use super::Contact;

/// A straight edge of a body: points `origin + t dir`, t in [t0, t1], `dir`
/// a unit vector across the unit `normal`; body material lies on the side
/// opposite to the normal.
#[derive(Clone, Copy, Debug)]
pub struct Edge {
    pub origin: [f64; 2],
    pub dir: [f64; 2],
    pub normal: [f64; 2],
    pub t0: f64,
    pub t1: f64,
}

impl Edge {
    #[inline(always)]
    pub fn at(&self, t: f64) -> [f64; 2] {
        add(self.origin, scale(self.dir, t))
    }

    /// Depth of point p below this edge, if p lies over the edge and at most max_depth deep.
    #[inline(always)]
    pub fn depth_of(&self, p: [f64; 2], max_depth: f64) -> Option<f64> {
        let r = sub(p, self.origin);
        self.depth_over(r, -dot(r, self.normal), max_depth)
    }

    /// `depth_of` for the point at `r` from the origin, `depth` below the line.
    #[inline(always)]
    fn depth_over(&self, r: [f64; 2], depth: f64, max_depth: f64) -> Option<f64> {
        if depth <= 0.0 || depth > max_depth {
            return None;
        }
        let t = dot(r, self.dir);
        if t < self.t0 || t > self.t1 {
            return None;
        }
        Some(depth)
    }
}

/// Height a link edge's two ends must both keep above another body's surface
/// line [m] for `edge_on_convex` to skip that body's ends: far above the
/// rounding of coordinates (1e-17 m at 0.1 m), far below any contact depth.
pub const CLEAR: f64 = 1e-12;

/// A convex body a link edge meets: `facing`, the edge it meets (its ends are
/// corners of the body), the body's two other lines, and its corner on the far
/// line, if any (a silent tooth: the top land and far flank, the far tip corner).
#[derive(Clone, Copy, Debug)]
pub struct Convex<'a> {
    pub facing: &'a Edge,
    pub lines: [&'a Edge; 2],
    pub far_corner: Option<[f64; 2]>,
}

/// Depth, outward normal and line (0 the flank, 1 its end cap, 2 the other
/// flank) of point `p` in a link plate near its flank `link`: behind the
/// flank's line, not before its pin end `t0`, and behind the plate's `other`
/// flank. The flank's open inner end `t1` is closed by its end cap, the
/// line across the flank there (the link tooth's tip and inside flank, which
/// the shape does not model, lie behind it), so a point entering there is
/// seen from zero depth: the depth is the distance to the nearest line,
/// continuous along any path inside.
#[inline(always)]
fn in_link_plate(p: [f64; 2], link: &Edge, other: &Edge) -> Option<(f64, [f64; 2], u8)> {
    let r = sub(p, link.origin);
    let depth = -dot(r, link.normal);
    if depth <= 0.0 {
        return None;
    }
    let t = dot(r, link.dir);
    if t < link.t0 || t > link.t1 {
        return None;
    }
    let beyond = -dot(sub(p, other.origin), other.normal);
    if beyond <= 0.0 {
        return None;
    }
    let mut nearest = (depth, link.normal, 0);
    if link.t1 - t < nearest.0 {
        nearest = (link.t1 - t, link.dir, 1);
    }
    if beyond < nearest.0 {
        nearest = (beyond, other.normal, 2);
    }
    Some(nearest)
}

/// The ends of link edge `link` inside the convex `body` (as in
/// `edge_on_convex`), written to `out` from its start: their number, and
/// whether both ends clear the facing line by `CLEAR`.
#[inline(always)]
pub(crate) fn link_ends_in_convex(
    link: &Edge,
    body: &Convex,
    max_depth: f64,
    out: &mut [Contact; 5],
) -> (usize, bool) {
    let facing = body.facing;
    let mut n = 0;
    let mut clear = true;
    'ends: for (vertex, t) in [(0u8, link.t0), (1, link.t1)] {
        let p = link.at(t);
        let r = sub(p, facing.origin);
        let depth = -dot(r, facing.normal);
        clear &= depth < -CLEAR;
        if depth <= 0.0 || dot(r, facing.dir) > facing.t1 {
            continue;
        }
        let mut nearest = (depth, facing.normal, vertex);
        for (k, e) in body.lines.iter().enumerate() {
            let d = -dot(sub(p, e.origin), e.normal);
            if d <= 0.0 {
                continue 'ends;
            }
            if d < nearest.0 {
                nearest = (d, e.normal, 4 + 2 * k as u8 + vertex);
            }
        }
        let (depth, normal, vertex) = nearest;
        if depth <= max_depth {
            out[n] = Contact {
                point: p,
                normal,
                depth,
                vertex,
            };
            n += 1;
        }
    }
    (n, clear)
}

/// Edge `link` of a link plate (its other flank `other`) against a convex
/// body. A link end is in contact when it lies inside every line of the body
/// and not past the facing edge's `t1` (the root); a corner of the body (the
/// facing edge's `t0` end, the far corner) when it lies in the plate
/// (`in_link_plate`). Either way the depth and normal are those of the
/// nearest line, so a corner that rides over the other body's tip or end is
/// seen from zero depth instead of sinking unseen until a facing line finds
/// it deep. The facing edge's `t1` end is met on the link edge alone, within
/// its range. Vertices: 0, 1 the link ends on `facing`, 4 + 2 k + (0, 1) on
/// `lines[k]`; 2, 3 the facing edge's ends and 8 the far corner on the link
/// edge, 9 + c on its end cap, 11 + c on the other flank (c = 0 the facing
/// edge's `t0` end, 1 the far corner). Two nearly parallel overlapping edges
/// give the two ends of their overlap, a discrete line load. `skip_clear`:
/// when both link ends clear the facing line (by `CLEAR`) and the link's
/// outward normal does not point along the facing one, the plate near the
/// edge lies further out still (it lies behind the edge and within its
/// range), so no point of the body (behind its facing line) can lie in it
/// and the body's corners are not tested (the reference kernel tests the
/// facing edge's ends always). Returns the number of contacts (at most 5).
#[inline]
pub fn edge_on_convex(
    link: &Edge,
    other: &Edge,
    body: &Convex,
    max_depth: f64,
    skip_clear: bool,
    out: &mut [Contact; 5],
) -> usize {
    let (mut n, clear) = link_ends_in_convex(link, body, max_depth, out);
    let facing = body.facing;
    let skip_facing = skip_clear && clear && dot(link.normal, facing.normal) <= 0.0;
    let tip_corner = |c: usize, p: [f64; 2], out: &mut [Contact; 5], n: &mut usize| {
        if let Some((depth, normal, line)) = in_link_plate(p, link, other) {
            if depth <= max_depth {
                out[*n] = Contact {
                    point: p,
                    normal: scale(normal, -1.0),
                    depth,
                    vertex: [[2, 8], [9, 10], [11, 12]][line as usize][c],
                };
                *n += 1;
            }
        }
    };
    if !skip_facing {
        tip_corner(0, facing.at(facing.t0), out, &mut n);
        // The facing edge's other end is no corner of the body (a tooth's
        // flank runs into its root there): an end of the overlap of the
        // two edges, met on the link edge only.
        let p = facing.at(facing.t1);
        if let Some(depth) = link.depth_of(p, max_depth) {
            out[n] = Contact {
                point: p,
                normal: scale(link.normal, -1.0),
                depth,
                vertex: 3,
            };
            n += 1;
        }
        if let Some(p) = body.far_corner {
            tip_corner(1, p, out, &mut n);
        }
    }
    n
}

/// Circle (radius r, centre c, on the link) against an edge of another body.
/// The force acts through the circle centre (a free roller).
#[inline]
pub fn circle_edge(c: [f64; 2], r: f64, body: &Edge, max_depth: f64) -> Option<Contact> {
    let rel = sub(c, body.origin);
    let dist = dot(rel, body.normal);
    let depth = r - dist;
    if depth <= 0.0 || depth > max_depth {
        return None;
    }
    let t = dot(rel, body.dir);
    if t < body.t0 || t > body.t1 {
        return None;
    }
    Some(Contact {
        point: c,
        normal: body.normal,
        depth,
        vertex: 0,
    })
}

/// Circle (radius r, centre c, on the link) inside a concave arc of radius
/// `seat_r` about `seat_c` (a roller in a tooth space); the arc spans the
/// directions within `cos_half` of `mid_dir`.
#[inline]
pub fn circle_in_arc(
    c: [f64; 2],
    r: f64,
    seat_c: [f64; 2],
    seat_r: f64,
    mid_dir: [f64; 2],
    cos_half: f64,
    max_depth: f64,
) -> Option<Contact> {
    let rel = sub(c, seat_c);
    let d = dot(rel, rel).sqrt();
    let depth = d + r - seat_r;
    if depth <= 0.0 || depth > max_depth || d <= 0.0 {
        return None;
    }
    if dot(rel, mid_dir) < d * cos_half {
        return None;
    }
    Some(Contact {
        point: c,
        normal: scale(rel, -1.0 / d),
        depth,
        vertex: 0,
    })
}

/// Point p (on the link) against a convex arc of radius `radius` about
/// `centre`, material inside the circle; the arc spans directions within
/// `cos_half` of `mid_dir`.
#[inline]
pub fn point_convex_arc(
    p: [f64; 2],
    centre: [f64; 2],
    radius: f64,
    mid_dir: [f64; 2],
    cos_half: f64,
    max_depth: f64,
) -> Option<Contact> {
    let rel = sub(p, centre);
    let d2 = dot(rel, rel);
    let r_in = radius - max_depth;
    if d2 >= radius * radius || d2 <= r_in * r_in {
        return None;
    }
    let d = d2.sqrt();
    if dot(rel, mid_dir) < d * cos_half {
        return None;
    }
    Some(Contact {
        point: p,
        normal: scale(rel, 1.0 / d),
        depth: radius - d,
        vertex: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A link edge against the segment `body` alone: its end caps bound it;
    /// the link's other flank is a line 1 m behind its edge.
    fn edge_edge(link: &Edge, body: &Edge, max_depth: f64, out: &mut [Contact; 5]) -> usize {
        let cap = |t: f64, s: f64| Edge {
            origin: body.at(t),
            dir: body.normal,
            normal: scale(body.dir, s),
            t0: 0.0,
            t1: 0.0,
        };
        let (c0, c1) = (cap(body.t0, -1.0), cap(body.t1, 1.0));
        let other = Edge {
            origin: sub(link.origin, link.normal),
            normal: scale(link.normal, -1.0),
            ..*link
        };
        let body = Convex {
            facing: body,
            lines: [&c0, &c1],
            far_corner: None,
        };
        edge_on_convex(link, &other, &body, max_depth, true, out)
    }

    fn flat(y: f64) -> Edge {
        // Body material below y, surface normal +y.
        Edge {
            origin: [0.0, y],
            dir: [1.0, 0.0],
            normal: [0.0, 1.0],
            t0: -1.0,
            t1: 1.0,
        }
    }

    #[test]
    fn parallel_overlapping_edges_give_the_two_ends_of_the_overlap() {
        // Link edge on top of the body, sunk 1 um, material above, overlapping [0.5, 1].
        let link = Edge {
            origin: [0.5, -1e-6],
            dir: [1.0, 0.0],
            normal: [0.0, -1.0],
            t0: 0.0,
            t1: 2.0,
        };
        let mut out = [Contact::default(); 5];
        let n = edge_edge(&link, &flat(0.0), 1e-3, &mut out);
        assert_eq!(n, 2);
        let xs: Vec<f64> = out[..n].iter().map(|c| c.point[0]).collect();
        assert!(xs.iter().any(|&x| (x - 0.5).abs() < 1e-12));
        assert!(xs.iter().any(|&x| (x - 1.0).abs() < 1e-12));
        for c in &out[..n] {
            assert!((c.depth - 1e-6).abs() < 1e-12);
            assert!((c.normal[1] - 1.0).abs() < 1e-12, "pushes the link up");
        }
    }

    #[test]
    fn separated_edges_give_nothing() {
        let link = Edge {
            origin: [0.0, 1e-6],
            dir: [1.0, 0.0],
            normal: [0.0, -1.0],
            t0: 0.0,
            t1: 0.5,
        };
        let mut out = [Contact::default(); 5];
        assert_eq!(edge_edge(&link, &flat(0.0), 1e-3, &mut out), 0);
    }

    #[test]
    fn a_body_end_in_a_link_edge_clear_of_the_body_line_is_found() {
        // The link edge's ends are both above the body's line, but it is
        // tilted with its normal partly along the body's, and the body's end
        // (1, 0) lies 0.1 mm inside it: the end test must still run.
        let depth = 1e-4;
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let normal = [-h, h];
        let link = Edge {
            origin: add([1.0, 0.0], scale(normal, depth)),
            dir: [h, h],
            normal,
            t0: -0.5 * depth,
            t1: 1e-3,
        };
        assert!(link.at(link.t0)[1] > CLEAR && link.at(link.t1)[1] > CLEAR);
        let mut out = [Contact::default(); 5];
        assert_eq!(edge_edge(&link, &flat(0.0), 1e-3, &mut out), 1);
        assert_eq!(out[0].vertex, 3);
        assert!((out[0].depth - depth).abs() < 1e-15);
        // Turned to face the body (normals opposed), the same clear edge has
        // its material above it: nothing.
        let facing = Edge {
            normal: [h, -h],
            ..link
        };
        assert_eq!(edge_edge(&facing, &flat(0.0), 1e-3, &mut out), 0);
    }

    #[test]
    fn a_point_deeper_than_max_depth_is_the_far_side_and_ignored() {
        assert!(flat(0.0).depth_of([0.0, -2e-3], 1e-3).is_none());
        assert!(flat(0.0).depth_of([0.0, -0.5e-3], 1e-3).is_some());
    }

    #[test]
    fn circle_on_edge_depth() {
        let c = circle_edge([0.2, 0.9e-3], 1e-3, &flat(0.0), 1e-3).unwrap();
        assert!((c.depth - 0.1e-3).abs() < 1e-12);
        assert_eq!(c.point, [0.2, 0.9e-3]);
    }

    #[test]
    fn roller_in_seat_is_pushed_towards_the_seat_centre() {
        let c = circle_in_arc(
            [0.0, -0.6e-3],
            0.5e-3,
            [0.0, 0.0],
            1e-3,
            [0.0, -1.0],
            0.5,
            1e-3,
        )
        .unwrap();
        assert!((c.depth - 0.1e-3).abs() < 1e-12);
        assert!((c.normal[1] - 1.0).abs() < 1e-12);
        // Outside the seat angle: nothing.
        assert!(circle_in_arc(
            [0.6e-3, 0.0],
            0.5e-3,
            [0.0; 2],
            1e-3,
            [0.0, -1.0],
            0.5,
            1e-3
        )
        .is_none());
    }

    #[test]
    fn point_on_convex_shoe() {
        let c =
            point_convex_arc([0.0, 0.5 - 1e-5], [0.0, 0.0], 0.5, [0.0, 1.0], 0.9, 1e-3).unwrap();
        assert!((c.depth - 1e-5).abs() < 1e-12);
        assert!((c.normal[1] - 1.0).abs() < 1e-12);
        assert!(
            point_convex_arc([0.5 - 1e-5, 0.0], [0.0; 2], 0.5, [0.0, 1.0], 0.9, 1e-3).is_none()
        );
    }
}
