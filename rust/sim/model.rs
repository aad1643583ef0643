//! The torso's kinematic tree and mass distribution, built from [`super::anthropometry`].
//!
//! Twenty revolute joints in a tree rooted at a fixed pelvis, origin at the waist joint,
//! x forward, y left, z up. A 3-DOF joint is a chain of three revolute joints at one point;
//! the two inner links of such a chain are "virtual" (a gram of mass, so every body is
//! well defined) and the third carries the segment. At zero angles the torso stands upright
//! with the arms hanging, every link frame aligned with the robot frame, and each joint's
//! origin at its parent's frame origin plus `offset`.
//!
//! Sign conventions make positive angles the anatomical names: flexion forward, abduction
//! away from the midline, internal rotation, pronation, radial deviation, waist and neck
//! turning and bending to the left. Left and right arms mirror each other.

use nalgebra::{Matrix3, Vector3};

use super::anthropometry::{
    self as anth, Body, JointRange, FOREARM, HAND, HEAD, MIDDLE_TRUNK, UPPER_ARM, UPPER_TRUNK,
};

/// Number of joints (degrees of freedom).
pub const N_DOF: usize = 20;
/// Joints per arm: shoulder abduction, flexion, rotation; elbow; wrist pronation, flexion,
/// deviation.
pub const ARM_DOF: usize = 7;
/// Index of each arm's first joint (shoulder abduction): left, right.
pub const ARM_BASE: [usize; 2] = [6, 13];
/// Offset of the elbow joint within an arm's joints (its origin is the elbow's centre).
pub const ELBOW_JOINT: usize = 3;
/// Index of the first waist joint.
pub const WAIST_BASE: usize = 0;
/// Index of the first neck joint.
pub const NECK_BASE: usize = 3;

/// Mass of a virtual link inside a 3-DOF chain, kilograms.
const VIRTUAL_MASS_KG: f64 = 1e-3;
/// Principal inertia of a virtual link, kg·m².
const VIRTUAL_INERTIA: f64 = 1e-7;

/// The 20 joint names, in index order.
pub const JOINT_NAMES: [&str; N_DOF] = [
    "waist_yaw",
    "waist_pitch",
    "waist_roll",
    "neck_yaw",
    "neck_pitch",
    "neck_roll",
    "left_shoulder_abduction",
    "left_shoulder_flexion",
    "left_shoulder_rotation",
    "left_elbow_flexion",
    "left_wrist_pronation",
    "left_wrist_flexion",
    "left_wrist_deviation",
    "right_shoulder_abduction",
    "right_shoulder_flexion",
    "right_shoulder_rotation",
    "right_elbow_flexion",
    "right_wrist_pronation",
    "right_wrist_flexion",
    "right_wrist_deviation",
];

/// A rigid link's mass properties in its own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Mass, kilograms.
    pub mass_kg: f64,
    /// Centre of mass in the link frame, metres.
    pub com: Vector3<f64>,
    /// Principal moments of inertia about the centre of mass, along the link frame's axes,
    /// kg·m².
    pub inertia: Vector3<f64>,
}

impl Link {
    fn virtual_link() -> Self {
        Self {
            mass_kg: VIRTUAL_MASS_KG,
            com: Vector3::zeros(),
            inertia: Vector3::repeat(VIRTUAL_INERTIA),
        }
    }
}

/// One revolute joint and the link it moves.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint's name, one of [`JOINT_NAMES`].
    pub name: &'static str,
    /// The parent joint (whose link this joint is mounted on), or `None` for the pelvis.
    pub parent: Option<usize>,
    /// Joint origin in the parent link's frame, metres.
    pub offset: Vector3<f64>,
    /// Unit rotation axis in the parent link's frame (equal to the child's at any angle).
    pub axis: Vector3<f64>,
    /// Range of motion and torque limit.
    pub range: JointRange,
    /// The child link.
    pub link: Link,
}

/// The whole torso: joints in topological order (a parent precedes its children).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    joints: Vec<Joint>,
    hand_point: [Vector3<f64>; 2],
    arm_length_m: f64,
    /// Bit j of `ancestors[i]` is set when joint j moves link i (j = i included).
    ancestors: [u32; N_DOF],
}

fn segment_link(body: &Body, seg: &anth::Segment, com_z: f64) -> Link {
    let [about_y, about_x, about_long] = body.principal_inertia(seg);
    Link {
        mass_kg: body.mass(seg),
        com: Vector3::new(0.0, 0.0, com_z),
        inertia: Vector3::new(about_x, about_y, about_long),
    }
}

/// The trunk above the waist: de Leva's upper and middle trunk combined (parallel axes).
fn trunk_link(body: &Body) -> Link {
    let l_mid = body.length(&MIDDLE_TRUNK);
    let l_up = body.length(&UPPER_TRUNK);
    // Both segments are measured from their upper end point; the waist is at the omphalion.
    let z_mid = l_mid * (1.0 - MIDDLE_TRUNK.com_fraction);
    let z_up = l_mid + l_up * (1.0 - UPPER_TRUNK.com_fraction);
    let (m_mid, m_up) = (body.mass(&MIDDLE_TRUNK), body.mass(&UPPER_TRUNK));
    let m = m_mid + m_up;
    let z = (m_mid * z_mid + m_up * z_up) / m;
    let [my, mx, mz] = body.principal_inertia(&MIDDLE_TRUNK);
    let [uy, ux, uz] = body.principal_inertia(&UPPER_TRUNK);
    let shift = m_mid * (z_mid - z).powi(2) + m_up * (z_up - z).powi(2);
    Link {
        mass_kg: m,
        com: Vector3::new(0.0, 0.0, z),
        inertia: Vector3::new(mx + ux + shift, my + uy + shift, mz + uz),
    }
}

/// One row of the joint table: parent, offset, axis, range, link.
type Row = (Option<usize>, Vector3<f64>, Vector3<f64>, JointRange, Link);

/// The seven joints of one arm (`s` = +1 left, -1 right: the right arm mirrors the left
/// in y, so axes that a y-mirror flips change sign).
fn arm_rows(body: &Body, side: usize, l_trunk: f64) -> [Row; ARM_DOF] {
    let s = if side == 0 { 1.0 } else { -1.0 };
    let b = ARM_BASE[side];
    let (x, y, zero) = (Vector3::x(), Vector3::y(), Vector3::zeros());
    let down = -Vector3::z();
    let l_ua = body.length(&UPPER_ARM);
    let l_fa = body.length(&FOREARM);
    let l_hand = body.length(&HAND);
    let shoulder = Vector3::new(0.0, s * body.shoulder_half_breadth(), l_trunk);
    let upper = segment_link(body, &UPPER_ARM, -l_ua * UPPER_ARM.com_fraction);
    let fore = segment_link(body, &FOREARM, -l_fa * FOREARM.com_fraction);
    let hand = segment_link(body, &HAND, -l_hand * HAND.com_fraction);
    let v = Link::virtual_link();
    [
        (Some(2), shoulder, s * x, anth::SHOULDER[0], v),
        (Some(b), zero, -y, anth::SHOULDER[1], v),
        (Some(b + 1), zero, s * down, anth::SHOULDER[2], upper),
        (Some(b + 2), l_ua * down, -y, anth::ELBOW, fore),
        (Some(b + 3), l_fa * down, s * down, anth::WRIST[0], v),
        (Some(b + 4), zero, -s * x, anth::WRIST[1], v),
        (Some(b + 5), zero, -y, anth::WRIST[2], hand),
    ]
}

impl Model {
    /// The torso of a body of the given size.
    #[must_use]
    pub fn new(body: &Body) -> Self {
        let (x, y, z, zero) = (Vector3::x(), Vector3::y(), Vector3::z(), Vector3::zeros());
        let l_trunk = body.length(&MIDDLE_TRUNK) + body.length(&UPPER_TRUNK);
        let l_head = body.length(&HEAD);
        let l_hand = body.length(&HAND);
        let v = Link::virtual_link();
        // Neck at the top of the trunk; the head's COM fraction is measured from the vertex.
        let neck = Vector3::new(0.0, 0.0, l_trunk);
        let head = segment_link(body, &HEAD, l_head * (1.0 - HEAD.com_fraction));
        let axial: [Row; 6] = [
            // Waist: yaw, pitch (flexion), roll (bending left); the trunk rides on the roll link.
            (None, zero, z, anth::WAIST[0], v),
            (Some(0), zero, y, anth::WAIST[1], v),
            (Some(1), zero, -x, anth::WAIST[2], trunk_link(body)),
            (Some(2), neck, z, anth::NECK[0], v),
            (Some(3), zero, y, anth::NECK[1], v),
            (Some(4), zero, -x, anth::NECK[2], head),
        ];
        let rows = axial
            .into_iter()
            .chain(arm_rows(body, 0, l_trunk))
            .chain(arm_rows(body, 1, l_trunk));
        let joints: Vec<Joint> = rows
            .zip(JOINT_NAMES)
            .map(|((parent, offset, axis, range, link), name)| Joint {
                name,
                parent,
                offset,
                axis,
                range,
                link,
            })
            .collect();

        let mut ancestors = [0_u32; N_DOF];
        for i in 0..N_DOF {
            let mut bits = 1_u32 << i;
            let mut p = joints[i].parent;
            while let Some(j) = p {
                bits |= 1 << j;
                p = joints[j].parent;
            }
            ancestors[i] = bits;
        }
        let hand_point = Vector3::new(0.0, 0.0, -l_hand * HAND.com_fraction);
        Self {
            joints,
            hand_point: [hand_point, hand_point],
            arm_length_m: body.length(&UPPER_ARM)
                + body.length(&FOREARM)
                + l_hand * HAND.com_fraction,
            ancestors,
        }
    }

    /// The joints, in index order.
    #[must_use]
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The link carrying each hand (left, right).
    #[must_use]
    pub fn hand_link(&self, side: usize) -> usize {
        ARM_BASE[side] + ARM_DOF - 1
    }

    /// The hand's control point (the hand's centre of mass) in the hand link frame, metres.
    #[must_use]
    pub fn hand_point(&self, side: usize) -> Vector3<f64> {
        self.hand_point[side]
    }

    /// Shoulder centre to hand point with the arm straight, metres.
    #[must_use]
    pub fn arm_length_m(&self) -> f64 {
        self.arm_length_m
    }

    /// Bit mask of the joints that move link `i` (bit j for joint j, `i` included).
    #[must_use]
    pub fn ancestors(&self, i: usize) -> u32 {
        self.ancestors[i]
    }

    /// Joint origin of the shoulder of `side` at zero angles, robot frame, metres.
    #[must_use]
    pub fn rest_shoulder(&self, side: usize) -> Vector3<f64> {
        self.joints[ARM_BASE[side]].offset
    }

    /// Principal inertia of link `i` as a diagonal matrix, kg·m².
    #[must_use]
    pub fn inertia_matrix(&self, i: usize) -> Matrix3<f64> {
        Matrix3::from_diagonal(&self.joints[i].link.inertia)
    }
}

/// A reproducible pose for tests: joint `j` at `margin .. 1 - margin` of its range, drawn
/// by a xorshift generator from `seed`.
#[cfg(test)]
pub(crate) fn test_pose(model: &Model, seed: u64, margin: f64) -> [f64; N_DOF] {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    std::array::from_fn(|j| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let u = (s >> 11) as f64 / (1_u64 << 53) as f64;
        let r = &model.joints()[j].range;
        r.lower_rad + (margin + (1.0 - 2.0 * margin) * u) * (r.upper_rad - r.lower_rad)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tree_is_topological_and_named() {
        let m = Model::new(&Body::default());
        assert_eq!(m.joints().len(), N_DOF);
        for (i, j) in m.joints().iter().enumerate() {
            assert_eq!(j.name, JOINT_NAMES[i]);
            if let Some(p) = j.parent {
                assert!(p < i);
            }
            approx::assert_relative_eq!(j.axis.norm(), 1.0, epsilon = 1e-15);
        }
        assert_eq!(m.ancestors(m.hand_link(0)).count_ones(), 3 + 7);
    }

    #[test]
    fn masses_add_up_to_the_upper_body() {
        let body = Body::default();
        let m = Model::new(&body);
        let total: f64 = m.joints().iter().map(|j| j.link.mass_kg).sum();
        // Upper + middle trunk, head, 2 x (upper arm, forearm, hand) from Table 4.
        let expected = 73.0 * (0.1596 + 0.1633 + 0.0694 + 2.0 * (0.0271 + 0.0162 + 0.0061));
        approx::assert_relative_eq!(total, expected, epsilon = 0.02);
        assert!((0.6..0.65).contains(&m.arm_length_m()));
    }
}
