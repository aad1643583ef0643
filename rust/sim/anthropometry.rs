//! Human body data for the torso: segment lengths, masses, centres of mass and radii of
//! gyration, joint ranges of motion and joint torque limits, each from a cited table.
//!
//! # Sources
//!
//! - **Segment inertia**: P. de Leva (1996), "Adjustments to Zatsiorsky-Seluyanov's segment
//!   inertia parameters", *Journal of Biomechanics* 29(9):1223-1230, **Table 4, male
//!   column**. The reference subject is 73.0 kg and 1.741 m; lengths scale with stature and
//!   masses with body mass. Radii of gyration are given as fractions of the segment length
//!   about the sagittal, transverse and longitudinal axes.
//! - **Shoulder breadth**: biacromial breadth 0.259 x stature, from the segment-length
//!   proportions of Drillis and Contini (1966) as reproduced in D. A. Winter, *Biomechanics
//!   and Motor Control of Human Movement*, 4th ed. (2009), Fig. 4.1. The shoulder joint centres
//!   are placed at the acromia, which overestimates their separation by a few centimetres.
//! - **Ranges of motion**: American Academy of Orthopaedic Surgeons (1965), *Joint Motion:
//!   Method of Measuring and Recording* (the AAOS normal values, also tabulated in Greene and
//!   Heckman, *The Clinical Measurement of Joint Motion*, AAOS 1994).
//! - **Torque limits**: rounded maximal isometric joint moments of adult males: upper limb
//!   from K. R. S. Holzbaur, W. M. Murray and S. L. Delp (2005), "A model of the upper
//!   extremity for simulating musculoskeletal surgery and analyzing neuromuscular control",
//!   *Annals of Biomedical Engineering* 33(6):829-840 (their comparison with measured
//!   strength); neck from A. N. Vasavada, S. Li and S. L. Delp (2001), "Three-dimensional
//!   isometric strength of neck muscles in humans", *Spine* 26(17):1904-1909; trunk from the
//!   trunk-strength data of NASA-STD-3000, *Man-Systems Integration Standards*, Vol. I,
//!   Sec. 4.9 (1995). The values are deliberately at the low end of the reported ranges:
//!   they are limits a typical adult reaches, not peaks of trained subjects.
//!
//! All outputs are SI: metres, kilograms, kg·m², radians, N·m.

/// de Leva's reference stature (Table 4, males), metres.
pub const REFERENCE_STATURE_M: f64 = 1.741;
/// de Leva's reference body mass (Table 4, males), kilograms.
pub const REFERENCE_MASS_KG: f64 = 73.0;

/// One body segment from de Leva (1996) Table 4 (males), at the reference subject.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Segment length at the reference stature, metres.
    pub length_m: f64,
    /// Fraction of body mass.
    pub mass_fraction: f64,
    /// Centre of mass, as a fraction of the length from the proximal end point.
    pub com_fraction: f64,
    /// Radii of gyration as fractions of the length, about the (sagittal, transverse,
    /// longitudinal) axes as de Leva lists them.
    pub gyration: [f64; 3],
}

/// Upper trunk, suprasternale to xiphoid (de Leva's UPT).
pub const UPPER_TRUNK: Segment = Segment {
    length_m: 0.1707,
    mass_fraction: 0.1596,
    com_fraction: 0.2999,
    gyration: [0.716, 0.454, 0.659],
};
/// Middle trunk, xiphoid to omphalion (de Leva's MPT).
pub const MIDDLE_TRUNK: Segment = Segment {
    length_m: 0.2155,
    mass_fraction: 0.1633,
    com_fraction: 0.4502,
    gyration: [0.482, 0.383, 0.468],
};
/// Head and neck, vertex to cervicale (C7); the COM fraction is from the vertex.
pub const HEAD: Segment = Segment {
    length_m: 0.2429,
    mass_fraction: 0.0694,
    com_fraction: 0.5002,
    gyration: [0.303, 0.315, 0.261],
};
/// Upper arm, shoulder joint centre to elbow joint centre.
pub const UPPER_ARM: Segment = Segment {
    length_m: 0.2817,
    mass_fraction: 0.0271,
    com_fraction: 0.5772,
    gyration: [0.285, 0.269, 0.158],
};
/// Forearm, elbow joint centre to wrist joint centre (stylion).
pub const FOREARM: Segment = Segment {
    length_m: 0.2689,
    mass_fraction: 0.0162,
    com_fraction: 0.4574,
    gyration: [0.276, 0.265, 0.121],
};
/// Hand, wrist joint centre to the third metacarpale.
pub const HAND: Segment = Segment {
    length_m: 0.0862,
    mass_fraction: 0.0061,
    com_fraction: 0.7900,
    gyration: [0.628, 0.513, 0.401],
};

/// Biacromial breadth as a fraction of stature (Drillis and Contini, via Winter 2009).
pub const SHOULDER_BREADTH_FRACTION: f64 = 0.259;

/// Degrees to radians, for the tables below (which are in degrees, as published).
const fn deg(x: f64) -> f64 {
    x * std::f64::consts::PI / 180.0
}

/// A joint's range of motion and torque limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRange {
    /// Lower limit, radians.
    pub lower_rad: f64,
    /// Upper limit, radians.
    pub upper_rad: f64,
    /// Largest torque the joint's muscles produce, N·m (symmetric).
    pub max_torque_nm: f64,
}

const fn range(lower_deg: f64, upper_deg: f64, max_torque_nm: f64) -> JointRange {
    JointRange {
        lower_rad: deg(lower_deg),
        upper_rad: deg(upper_deg),
        max_torque_nm,
    }
}

/// Waist (thoracolumbar spine): axial rotation 45 each way, flexion 80 / extension 25,
/// lateral bending 35 each way (AAOS); torque limits 80, 150 and 120 N·m.
pub const WAIST: [JointRange; 3] = [
    range(-45.0, 45.0, 80.0),
    range(-25.0, 80.0, 150.0),
    range(-35.0, 35.0, 120.0),
];
/// Neck (cervical spine): rotation 60 each way, flexion 45 / extension 45, lateral bending
/// 45 each way (AAOS); torque limits 10, 20 and 20 N·m (Vasavada et al. 2001, rounded down).
pub const NECK: [JointRange; 3] = [
    range(-60.0, 60.0, 10.0),
    range(-45.0, 45.0, 20.0),
    range(-45.0, 45.0, 20.0),
];
/// Shoulder: abduction 180 (adduction past the body to 45), flexion 180 / extension 60,
/// internal rotation 70 / external rotation 90 (AAOS); torque limits 60, 80 and 40 N·m.
pub const SHOULDER: [JointRange; 3] = [
    range(-45.0, 180.0, 60.0),
    range(-60.0, 180.0, 80.0),
    range(-90.0, 70.0, 40.0),
];
/// Elbow: flexion 0 to 150 (AAOS); torque limit 60 N·m.
pub const ELBOW: JointRange = range(0.0, 150.0, 60.0);
/// Wrist (with the forearm's pronation): pronation 80 / supination 80, flexion 80 /
/// extension 70, radial deviation 20 / ulnar deviation 30 (AAOS); torque limits 7, 10, 10 N·m.
pub const WRIST: [JointRange; 3] = [
    range(-80.0, 80.0, 7.0),
    range(-70.0, 80.0, 10.0),
    range(-30.0, 20.0, 10.0),
];

/// A body's size: stature and mass, from which every segment is scaled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    stature_m: f64,
    mass_kg: f64,
}

impl Default for Body {
    /// de Leva's reference male: 1.741 m, 73.0 kg.
    fn default() -> Self {
        Self {
            stature_m: REFERENCE_STATURE_M,
            mass_kg: REFERENCE_MASS_KG,
        }
    }
}

impl Body {
    /// A body of the given stature (metres) and mass (kilograms).
    ///
    /// # Errors
    ///
    /// [`crate::Error::InvalidParameter`] unless 1.0 <= stature <= 2.5 m and
    /// 20 <= mass <= 250 kg.
    pub fn new(stature_m: f64, mass_kg: f64) -> crate::Result<Self> {
        if !(1.0..=2.5).contains(&stature_m) {
            return Err(crate::Error::InvalidParameter {
                name: "stature_m",
                expected: "a stature between 1.0 and 2.5 m",
                got: stature_m,
            });
        }
        if !(20.0..=250.0).contains(&mass_kg) {
            return Err(crate::Error::InvalidParameter {
                name: "mass_kg",
                expected: "a body mass between 20 and 250 kg",
                got: mass_kg,
            });
        }
        Ok(Self { stature_m, mass_kg })
    }

    /// Stature, metres.
    #[must_use]
    pub fn stature_m(&self) -> f64 {
        self.stature_m
    }

    /// Body mass, kilograms.
    #[must_use]
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// A segment's length for this body, metres.
    #[must_use]
    pub fn length(&self, segment: &Segment) -> f64 {
        segment.length_m * self.stature_m / REFERENCE_STATURE_M
    }

    /// A segment's mass for this body, kilograms.
    #[must_use]
    pub fn mass(&self, segment: &Segment) -> f64 {
        segment.mass_fraction * self.mass_kg
    }

    /// A segment's principal moments of inertia about its centre of mass, kg·m², from de
    /// Leva's (sagittal, transverse, longitudinal) radii. The torso model applies them about
    /// the medio-lateral (y), antero-posterior (x) and long (z at rest) axes; the first two
    /// differ by a few per cent, so the reading of de Leva's column names hardly matters.
    #[must_use]
    pub fn principal_inertia(&self, segment: &Segment) -> [f64; 3] {
        let l = self.length(segment);
        let m = self.mass(segment);
        segment.gyration.map(|r| m * (r * l) * (r * l))
    }

    /// Half the distance between the shoulder joint centres, metres.
    #[must_use]
    pub fn shoulder_half_breadth(&self) -> f64 {
        0.5 * SHOULDER_BREADTH_FRACTION * self.stature_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn reference_subject_matches_the_table() {
        let b = Body::default();
        assert_relative_eq!(b.length(&UPPER_ARM), 0.2817, epsilon = 1e-12);
        assert_relative_eq!(b.mass(&UPPER_ARM), 0.0271 * 73.0, epsilon = 1e-12);
        let i = b.principal_inertia(&FOREARM);
        let m = 0.0162 * 73.0;
        assert_relative_eq!(i[2], m * (0.121_f64 * 0.2689).powi(2), epsilon = 1e-12);
    }

    #[test]
    fn scaling_and_validation() {
        let b = Body::new(1.8, 80.0).unwrap();
        assert!(b.length(&HAND) > HAND.length_m);
        assert!(Body::new(0.5, 70.0).is_err());
        assert!(Body::new(1.7, f64::NAN).is_err());
    }

    #[test]
    fn ranges_are_ordered_and_torques_positive() {
        let all = WAIST.iter().chain(&NECK).chain(&SHOULDER).chain(&WRIST);
        for r in all.chain(std::iter::once(&ELBOW)) {
            assert!(r.lower_rad < r.upper_rad);
            assert!(r.max_torque_nm > 0.0);
        }
    }
}
