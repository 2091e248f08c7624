//! An arm of the OPW kind (Brandstötter, Angerer & Hofbaur, "An analytical solution of the
//! inverse kinematics problem of industrial serial manipulators with an ortho-parallel basis
//! and a spherical wrist", 2014): its URDF, built here from the seven OPW lengths, and the
//! same arm as `rs-opw-kinematics` solves it, the independent peer braco's closed form is
//! compared with (tests) and timed against (benches). Needs `support/serial.rs` as the
//! crate's `serial` module.

use braco_kinematics::Chain;

use crate::serial::Joint;
use braco_robot::{Robot, SearchPath};
use nalgebra::Isometry3;
use rs_opw_kinematics::{
    glam::{DQuat, DVec3},
    kinematics_impl::OPWKinematics,
    parameters::opw_kinematics::Parameters,
    pose::Pose,
};

/// The ABB IRB 2400/10's OPW lengths, m (a1, a2, b, c1, c2, c3, c4), as `rs-opw-kinematics`
/// lists them from ABB's data sheet; zero offsets and no sign corrections, so that its
/// joint angles are the URDF's.
pub(crate) const IRB2400: [f64; 7] = [0.100, -0.135, 0.0, 0.615, 0.705, 0.755, 0.085];

/// The URDF of the OPW arm with lengths `l` (as [`IRB2400`]) and every joint in `±limit` rad:
/// at zero it stands straight up, joint 1 about z, 2 and 3 about y, the wrist z–y–z.
pub(crate) fn urdf(l: [f64; 7], limit: f64) -> String {
    let [a1, a2, b, c1, c2, c3, c4] = l;
    let (y, z) = ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let joints = [
        Joint::at([0.0, 0.0, c1], z, (-limit, limit)),
        Joint::at([a1, b, 0.0], y, (-limit, limit)),
        Joint::at([0.0, 0.0, c2], y, (-limit, limit)),
        Joint::at([a2, 0.0, 0.0], z, (-limit, limit)),
        Joint::at([0.0, 0.0, c3], y, (-limit, limit)),
        Joint::at([0.0, 0.0, c4], z, (-limit, limit)),
    ];
    crate::serial::urdf("opw", &joints, 2.0, None)
}

/// braco's chain of the OPW arm.
pub(crate) fn chain(l: [f64; 7], limit: f64) -> Chain {
    let robot = Robot::from_urdf_str(&urdf(l, limit), "opw.urdf".as_ref(), ".".as_ref(), &SearchPath::default(), true)
        .expect("the OPW arm's URDF loads");
    Chain::new(&robot, Some("l6")).expect("the OPW arm's chain")
}

/// The same arm in `rs-opw-kinematics`.
pub(crate) fn peer(l: [f64; 7]) -> OPWKinematics {
    let [a1, a2, b, c1, c2, c3, c4] = l;
    OPWKinematics::new(Parameters { a1, a2, b, c1, c2, c3, c4, ..Parameters::new() })
}

/// A pose in the peer's types.
pub(crate) fn pose(p: &Isometry3<f64>) -> Pose {
    let (t, q) = (p.translation.vector, p.rotation);
    Pose::from_parts(DVec3::new(t.x, t.y, t.z), DQuat::from_xyzw(q.i, q.j, q.k, q.w))
}
