//! Via-points to physics-rate targets: gap filling, workspace saturation and a C1 spline.
//!
//! Via-points arrive at the tracking rate `fps`, one row per frame, robot frame, metres.
//! Policy, per arm:
//!
//! - a row with any non-finite value is a gap: it holds the last valid via-point (rows
//!   before the first valid one take the first valid one; an arm with no valid row holds the
//!   given fallback, the hand's start position);
//! - a via-point outside the workspace is moved to its boundary and counted as unreachable:
//!   the workspace is the ball of radius [`REACH_FRACTION`] x arm length about the rest
//!   shoulder, cut by the plane `x = min_x` behind which lies the body;
//! - between frames the target follows a cubic Hermite spline with Catmull-Rom tangents
//!   (C1, through every via-point), which gives the target velocity; after the last frame the
//!   target holds still. The interpolated target is saturated again (a spline can overshoot
//!   the boundary) and its velocity is clipped to a maximum speed.
//!
//! Elbow targets ([`ViaPlan::with_elbows`]) are optional, one row per frame like the
//! via-points; a non-finite row means no elbow target there (the last one's direction holds,
//! as a via-point gap holds the last via-point). They become per-frame arm postures
//! ([`ViaPlan::set_postures`], solved by the simulator), which the controller holds
//! in the null space of the hand task: between two frames that both have one the posture is
//! interpolated linearly, else the nearer frame's holds.

use nalgebra::Vector3;
use ndarray::ArrayView2;

use super::model::ARM_DOF;
use crate::{Error, Result};

/// Fraction of the arm length the workspace ball reaches (a straight arm is singular).
pub const REACH_FRACTION: f64 = 0.95;
/// How far beyond the workspace a via-point may lie and still count as within it, metres: a
/// point retargeted onto the boundary lands on either side of it by rounding.
const BOUNDARY_TOLERANCE_M: f64 = 1e-9;
/// Default position of the plane behind which targets are unreachable, metres along x.
pub const DEFAULT_MIN_X_M: f64 = -0.10;

/// Where each hand may be sent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace {
    /// Ball centres (rest shoulders), left and right, robot frame.
    pub shoulders: [Vector3<f64>; 2],
    /// Ball radius, metres.
    pub radius_m: f64,
    /// Plane behind the body: targets need `x >= min_x_m`.
    pub min_x_m: f64,
}

impl Workspace {
    /// Moves `p` into the workspace of `side` (a point within a nanometre of it counts as
    /// inside); returns whether it moved.
    pub fn saturate(&self, side: usize, p: &mut Vector3<f64>) -> bool {
        let mut moved = false;
        if p.x < self.min_x_m - BOUNDARY_TOLERANCE_M {
            p.x = self.min_x_m;
            moved = true;
        }
        let c = self.shoulders[side];
        let d = *p - c;
        let n = d.norm();
        if n > self.radius_m + BOUNDARY_TOLERANCE_M {
            *p = c + d * (self.radius_m / n);
            moved = true;
        }
        moved
    }
}

/// The via-points of both arms, cleaned, with the spline over them.
#[derive(Debug, Clone, PartialEq)]
pub struct ViaPlan {
    points: [Vec<Vector3<f64>>; 2],
    fps: f64,
    unreachable: [usize; 2],
    max_saturation_m: [f64; 2],
    gaps: [usize; 2],
    workspace: Workspace,
    max_speed: f64,
    elbows: [Vec<Option<Vector3<f64>>>; 2],
    postures: [Vec<Option<[f64; ARM_DOF]>>; 2],
}

/// One arm's cleaned via-points with what cleaning them did.
struct CleanArm {
    points: Vec<Vector3<f64>>,
    unreachable: usize,
    max_saturation_m: f64,
    gaps: usize,
}

fn clean_arm(
    name: &'static str,
    via: &ArrayView2<'_, f64>,
    side: usize,
    workspace: &Workspace,
    fallback: Vector3<f64>,
) -> Result<CleanArm> {
    if via.ncols() != 3 {
        return Err(Error::shape(name, "(n_frames, 3)", via.shape()));
    }
    if via.nrows() == 0 {
        return Err(Error::Empty {
            name,
            expected: "at least one via-point",
        });
    }
    let valid = |i: usize| {
        let r = via.row(i);
        if r.iter().all(|v| v.is_finite()) {
            Some(Vector3::new(r[0], r[1], r[2]))
        } else {
            None
        }
    };
    let first = (0..via.nrows()).find_map(valid);
    let mut last = first.unwrap_or(fallback);
    workspace.saturate(side, &mut last);
    let mut points = Vec::with_capacity(via.nrows());
    let (mut unreachable, mut gaps, mut max_saturation_m) = (0, 0, 0.0_f64);
    for i in 0..via.nrows() {
        if let Some(mut p) = valid(i) {
            let given = p;
            if workspace.saturate(side, &mut p) {
                unreachable += 1;
                max_saturation_m = max_saturation_m.max((p - given).norm());
            }
            last = p;
        } else {
            gaps += 1;
        }
        points.push(last);
    }
    Ok(CleanArm {
        points,
        unreachable,
        max_saturation_m,
        gaps,
    })
}

/// `Ok` for a via-point rate a rollout can take: finite and `> 0` frames per second.
pub(crate) fn check_fps(fps: f64) -> Result<()> {
    if fps.is_finite() && fps > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "fps",
            expected: "a finite frame rate > 0",
            got: fps,
        })
    }
}

impl ViaPlan {
    /// Cleans the via-points of both arms (see the module docs for the policy).
    ///
    /// # Errors
    ///
    /// [`Error::Shape`] unless both arrays are `(n_frames, 3)` with the same `n_frames`;
    /// [`Error::Empty`] for zero frames; [`Error::InvalidParameter`] unless `fps` and
    /// `max_speed` are finite and positive.
    pub fn new(
        via_left: ArrayView2<'_, f64>,
        via_right: ArrayView2<'_, f64>,
        fps: f64,
        workspace: Workspace,
        fallback: [Vector3<f64>; 2],
        max_speed: f64,
    ) -> Result<Self> {
        check_fps(fps)?;
        if !(max_speed.is_finite() && max_speed > 0.0) {
            return Err(Error::InvalidParameter {
                name: "max_target_speed",
                expected: "a finite speed > 0",
                got: max_speed,
            });
        }
        let left = clean_arm("via_left", &via_left, 0, &workspace, fallback[0])?;
        let right = clean_arm("via_right", &via_right, 1, &workspace, fallback[1])?;
        if left.points.len() != right.points.len() {
            return Err(Error::shape(
                "via_right",
                format!("({}, 3) like via_left", left.points.len()),
                via_right.shape(),
            ));
        }
        Ok(Self {
            unreachable: [left.unreachable, right.unreachable],
            max_saturation_m: [left.max_saturation_m, right.max_saturation_m],
            gaps: [left.gaps, right.gaps],
            points: [left.points, right.points],
            fps,
            workspace,
            max_speed,
            elbows: [Vec::new(), Vec::new()],
            postures: [Vec::new(), Vec::new()],
        })
    }

    /// Adds elbow targets, `(n_frames, 3)` per arm like the via-points, robot frame, metres;
    /// a row with a non-finite value is no target at that frame.
    ///
    /// # Errors
    ///
    /// [`Error::Shape`] unless both arrays are `(n_frames, 3)` with the via-points' `n_frames`.
    pub fn with_elbows(
        mut self,
        elbow_left: ArrayView2<'_, f64>,
        elbow_right: ArrayView2<'_, f64>,
    ) -> Result<Self> {
        let n = self.n_frames();
        for (side, (name, rows)) in [("elbow_left", elbow_left), ("elbow_right", elbow_right)]
            .into_iter()
            .enumerate()
        {
            if rows.ncols() != 3 || rows.nrows() != n {
                return Err(Error::shape(
                    name,
                    format!("({n}, 3) like the via-points"),
                    rows.shape(),
                ));
            }
            self.elbows[side] = rows
                .rows()
                .into_iter()
                .map(|r| {
                    r.iter()
                        .all(|v| v.is_finite())
                        .then(|| Vector3::new(r[0], r[1], r[2]))
                })
                .collect();
        }
        Ok(self)
    }

    /// The elbow target of `side` at `frame`, if the plan has one there.
    #[must_use]
    pub fn elbow(&self, side: usize, frame: usize) -> Option<Vector3<f64>> {
        self.elbows[side].get(frame).copied().flatten()
    }

    /// Sets the arm postures of `side`, one per frame (`None`: the gains' posture there).
    pub fn set_postures(&mut self, side: usize, postures: Vec<Option<[f64; ARM_DOF]>>) {
        self.postures[side] = postures;
    }

    /// The arm posture of `side` at time `t_s`, if the plan has one there: linear between two
    /// frames that both have one, else the nearer frame's.
    #[must_use]
    pub fn posture(&self, side: usize, t_s: f64) -> Option<[f64; ARM_DOF]> {
        let p = &self.postures[side];
        let n = p.len();
        if n == 0 {
            return None;
        }
        let s = (t_s * self.fps).clamp(0.0, (n - 1) as f64);
        // Truncation is the intent: s is finite and in [0, n - 1].
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let i = (s.floor() as usize).min(n - 1);
        let u = s - i as f64;
        match (p[i], p.get(i + 1).copied().flatten()) {
            (Some(a), Some(b)) => Some(std::array::from_fn(|k| a[k] + (b[k] - a[k]) * u)),
            (a, b) => {
                if u < 0.5 {
                    a.or(b)
                } else {
                    b.or(a)
                }
            }
        }
    }

    /// Number of frames.
    #[must_use]
    pub fn n_frames(&self) -> usize {
        self.points[0].len()
    }

    /// Tracking rate, frames per second.
    #[must_use]
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// Time of the last frame, seconds (the first is at 0).
    #[must_use]
    pub fn duration_s(&self) -> f64 {
        (self.n_frames() - 1) as f64 / self.fps
    }

    /// Frames moved to the workspace boundary, per arm.
    #[must_use]
    pub fn unreachable_frames(&self) -> [usize; 2] {
        self.unreachable
    }

    /// The largest distance a via-point was moved to reach the workspace, metres, per arm
    /// (0 when none was out of reach).
    #[must_use]
    pub fn max_saturation_m(&self) -> [f64; 2] {
        self.max_saturation_m
    }

    /// Frames that were gaps (non-finite), per arm.
    #[must_use]
    pub fn gap_frames(&self) -> [usize; 2] {
        self.gaps
    }

    /// The cleaned via-point of `side` at `frame`.
    #[must_use]
    pub fn via_point(&self, side: usize, frame: usize) -> Vector3<f64> {
        let p = &self.points[side];
        p[frame.min(p.len() - 1)]
    }

    /// Target position (m) and velocity (m/s) of `side` at time `t_s`.
    #[must_use]
    pub fn sample(&self, side: usize, t_s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let p = &self.points[side];
        let n = p.len();
        let s = t_s * self.fps;
        if n == 1 || s >= (n - 1) as f64 {
            return (p[n - 1], Vector3::zeros());
        }
        let s = s.max(0.0);
        // Truncation is the intent: s is finite and in [0, n - 1).
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let i = (s.floor() as usize).min(n - 2);
        let u = s - i as f64;
        let tangent = |k: usize| {
            if k == 0 {
                p[1] - p[0]
            } else if k == n - 1 {
                p[n - 1] - p[n - 2]
            } else {
                0.5 * (p[k + 1] - p[k - 1])
            }
        };
        let (m0, m1) = (tangent(i), tangent(i + 1));
        let (u2, u3) = (u * u, u * u * u);
        let x = (2.0 * u3 - 3.0 * u2 + 1.0) * p[i]
            + (u3 - 2.0 * u2 + u) * m0
            + (-2.0 * u3 + 3.0 * u2) * p[i + 1]
            + (u3 - u2) * m1;
        let dx_du = (6.0 * u2 - 6.0 * u) * p[i]
            + (3.0 * u2 - 4.0 * u + 1.0) * m0
            + (-6.0 * u2 + 6.0 * u) * p[i + 1]
            + (3.0 * u2 - 2.0 * u) * m1;
        let mut x = x;
        let mut v = dx_du * self.fps;
        if self.workspace.saturate(side, &mut x) {
            // On the boundary the target slides; drop the outward part of its velocity.
            let normal = (x - self.workspace.shoulders[side]).normalize();
            let out = v.dot(&normal);
            if out > 0.0 {
                v -= out * normal;
            }
        }
        let speed = v.norm();
        if speed > self.max_speed {
            v *= self.max_speed / speed;
        }
        (x, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use ndarray::Array2;

    fn ws() -> Workspace {
        Workspace {
            shoulders: [Vector3::new(0.0, 0.2, 0.4), Vector3::new(0.0, -0.2, 0.4)],
            radius_m: 0.6,
            min_x_m: -0.1,
        }
    }

    fn line(n: usize) -> Array2<f64> {
        Array2::from_shape_fn((n, 3), |(i, k)| [0.3, 0.2, 0.2][k] + 0.01 * i as f64)
    }

    #[test]
    fn spline_passes_through_via_points_with_consistent_velocity() {
        let via = Array2::from_shape_fn((40, 3), |(i, k)| {
            let t = i as f64 / 30.0;
            [
                0.3 + 0.1 * (3.0 * t).cos(),
                0.2 + 0.1 * (3.0 * t).sin(),
                0.2,
            ][k]
        });
        let plan = ViaPlan::new(
            via.view(),
            via.view(),
            30.0,
            ws(),
            [Vector3::zeros(); 2],
            10.0,
        )
        .unwrap();
        for f in 0..40 {
            let (x, _) = plan.sample(0, f as f64 / 30.0);
            assert_relative_eq!(x, plan.via_point(0, f), epsilon = 1e-12);
        }
        let h = 1e-6;
        for t in [0.1, 0.5, 0.77, 1.2] {
            let (xp, _) = plan.sample(0, t + h);
            let (xm, _) = plan.sample(0, t - h);
            let (_, v) = plan.sample(0, t);
            assert_relative_eq!(v, (xp - xm) / (2.0 * h), epsilon = 1e-6);
        }
        assert_eq!(plan.sample(0, 10.0).1, Vector3::zeros());
    }

    #[test]
    fn gaps_hold_the_last_valid_point() {
        let mut via = line(10);
        for i in [0, 4, 5, 9] {
            via[[i, 1]] = f64::NAN;
        }
        let plan = ViaPlan::new(
            via.view(),
            line(10).view(),
            30.0,
            ws(),
            [Vector3::zeros(); 2],
            5.0,
        )
        .unwrap();
        assert_eq!(plan.gap_frames(), [4, 0]);
        assert_eq!(plan.via_point(0, 0), plan.via_point(0, 1));
        assert_eq!(plan.via_point(0, 4), plan.via_point(0, 3));
        assert_eq!(plan.via_point(0, 9), plan.via_point(0, 8));
        let all_nan = Array2::from_elem((5, 3), f64::NAN);
        let fb = [Vector3::new(0.1, 0.2, 0.3), Vector3::zeros()];
        let plan = ViaPlan::new(all_nan.view(), line(5).view(), 30.0, ws(), fb, 5.0).unwrap();
        assert_eq!(plan.via_point(0, 3), fb[0]);
    }

    #[test]
    fn unreachable_points_saturate_and_are_counted() {
        let mut via = line(6);
        via.row_mut(2).assign(&ndarray::arr1(&[3.0, 0.2, 0.4])); // far in front
        via.row_mut(3).assign(&ndarray::arr1(&[-0.5, 0.2, 0.4])); // behind the body
        let plan = ViaPlan::new(
            via.view(),
            line(6).view(),
            30.0,
            ws(),
            [Vector3::zeros(); 2],
            5.0,
        )
        .unwrap();
        assert_eq!(plan.unreachable_frames(), [2, 0]);
        // 3 m ahead goes back 2.4 m onto the ball; 0.5 m behind, 0.4 m onto the plane.
        assert_relative_eq!(plan.max_saturation_m()[0], 2.4, epsilon = 1e-12);
        assert_relative_eq!(plan.max_saturation_m()[1], 0.0);
        let p = plan.via_point(0, 2);
        assert_relative_eq!((p - ws().shoulders[0]).norm(), 0.6, epsilon = 1e-12);
        assert!(plan.via_point(0, 3).x >= -0.1);
        for k in 0..200 {
            let (x, v) = plan.sample(0, f64::from(k) * 0.001);
            assert!((x - ws().shoulders[0]).norm() <= 0.6 + 1e-12);
            assert!(v.norm() <= 5.0 + 1e-12);
        }
    }

    #[test]
    fn shapes_and_parameters_are_checked() {
        let bad = Array2::<f64>::zeros((5, 2));
        let ok = line(5);
        let z = [Vector3::zeros(); 2];
        assert!(ViaPlan::new(bad.view(), ok.view(), 30.0, ws(), z, 5.0).is_err());
        assert!(ViaPlan::new(ok.view(), line(4).view(), 30.0, ws(), z, 5.0).is_err());
        assert!(ViaPlan::new(ok.view(), ok.view(), 0.0, ws(), z, 5.0).is_err());
        let empty = Array2::<f64>::zeros((0, 3));
        assert!(ViaPlan::new(empty.view(), empty.view(), 30.0, ws(), z, 5.0).is_err());
    }
}
