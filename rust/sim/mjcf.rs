//! The torso [`Model`] as a `MuJoCo` MJCF document: the same tree, axes, offsets, masses,
//! inertias, ranges and passive damping, no geometry and contacts off. Used to run the same
//! task in `MuJoCo` for comparison (`benches/python/mujoco_torso.py`), and to look at the torso
//! in the `MuJoCo` viewer. Each hand point is a site named `left_hand` / `right_hand`.

use std::fmt::Write as _;

use super::model::{Model, N_DOF};

fn v(x: &nalgebra::Vector3<f64>) -> String {
    format!("{:.9} {:.9} {:.9}", x.x, x.y, x.z)
}

/// MJCF text for `model` with passive joint damping `joint_damping` (N·m·s/rad) and time step
/// `dt_s`.
#[must_use]
pub fn to_mjcf(model: &Model, joint_damping: f64, dt_s: f64) -> String {
    let joints = model.joints();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); N_DOF];
    let mut roots = Vec::new();
    for (i, j) in joints.iter().enumerate() {
        match j.parent {
            Some(p) => children[p].push(i),
            None => roots.push(i),
        }
    }
    let mut out = String::new();
    out.push_str("<mujoco model=\"primimit_torso\">\n  <compiler angle=\"radian\"/>\n");
    let _ = writeln!(
        out,
        "  <option timestep=\"{dt_s}\" gravity=\"0 0 -9.81\"><flag contact=\"disable\"/></option>"
    );
    out.push_str("  <worldbody>\n");
    let mut stack: Vec<(usize, usize, bool)> = roots.iter().rev().map(|&r| (r, 2, true)).collect();
    // Iterative depth-first walk: (joint, indent, opening?).
    while let Some((i, depth, open)) = stack.pop() {
        let pad = " ".repeat(2 * depth);
        if !open {
            let _ = writeln!(out, "{pad}</body>");
            continue;
        }
        let j = &joints[i];
        let link = &j.link;
        let _ = writeln!(
            out,
            "{pad}<body name=\"{}\" pos=\"{}\">",
            j.name,
            v(&j.offset)
        );
        let _ = writeln!(
            out,
            "{pad}  <inertial pos=\"{}\" mass=\"{:.9}\" diaginertia=\"{}\"/>",
            v(&link.com),
            link.mass_kg,
            v(&link.inertia)
        );
        let _ = writeln!(
            out,
            "{pad}  <joint name=\"{}\" type=\"hinge\" axis=\"{}\" limited=\"true\" range=\"{:.9} {:.9}\" damping=\"{joint_damping}\"/>",
            j.name,
            v(&j.axis),
            j.range.lower_rad,
            j.range.upper_rad
        );
        for side in 0..2 {
            if model.hand_link(side) == i {
                let name = if side == 0 { "left_hand" } else { "right_hand" };
                let _ = writeln!(
                    out,
                    "{pad}  <site name=\"{name}\" pos=\"{}\"/>",
                    v(&model.hand_point(side))
                );
            }
        }
        stack.push((i, depth, false));
        for &c in children[i].iter().rev() {
            stack.push((c, depth + 1, true));
        }
    }
    out.push_str("  </worldbody>\n  <actuator>\n");
    for j in joints {
        let limit = j.range.max_torque_nm;
        let _ = writeln!(
            out,
            "    <motor name=\"{0}\" joint=\"{0}\" ctrllimited=\"true\" ctrlrange=\"{1} {2}\"/>",
            j.name, -limit, limit
        );
    }
    out.push_str("  </actuator>\n</mujoco>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::anthropometry::Body;

    #[test]
    fn every_joint_and_both_hands_appear_once() {
        let text = to_mjcf(&Model::new(&Body::default()), 0.5, 0.001);
        for name in crate::sim::JOINT_NAMES {
            assert_eq!(text.matches(&format!("<body name=\"{name}\"")).count(), 1);
        }
        assert_eq!(
            text.matches("<body ").count(),
            text.matches("</body>").count()
        );
        assert!(
            text.contains("site name=\"left_hand\"") && text.contains("site name=\"right_hand\"")
        );
    }
}
