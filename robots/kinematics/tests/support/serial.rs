//! URDFs of serial revolute arms for the tests and benches: links `l0` (the root) to `lN`,
//! each of 1 kg, joints `j1` … `jN` between them, and, where asked, a `tool` link fixed past
//! the last.

/// One revolute joint: its origin in the parent link (m, and rpy in rad), its axis, and its
/// limits (rad).
pub(crate) struct Joint {
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
    pub axis: [f64; 3],
    pub limits: (f64, f64),
}

impl Joint {
    /// About `axis` at `xyz` from the parent, the frame not turned, within `limits` rad.
    pub(crate) fn at(xyz: [f64; 3], axis: [f64; 3], limits: (f64, f64)) -> Joint {
        Joint { xyz, rpy: [0.0; 3], axis, limits }
    }
}

/// The arm's URDF: every joint's velocity limit `velocity` rad/s, and the `tool` link at
/// `tool` from the last link (none: no tool link).
pub(crate) fn urdf(name: &str, joints: &[Joint], velocity: f64, tool: Option<[f64; 3]>) -> String {
    let link = |n: &str| {
        format!(
            r#"<link name="{n}"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>"#
        )
    };
    let v = |v: [f64; 3]| format!("{} {} {}", v[0], v[1], v[2]);
    let mut out = format!(r#"<robot name="{name}">{}"#, link("l0"));
    for (k, j) in joints.iter().enumerate() {
        out += &link(&format!("l{}", k + 1));
        out += &format!(
            r#"<joint name="j{}" type="revolute"><parent link="l{k}"/><child link="l{}"/><origin xyz="{}" rpy="{}"/><axis xyz="{}"/><limit lower="{}" upper="{}" effort="100" velocity="{velocity}"/></joint>"#,
            k + 1,
            k + 1,
            v(j.xyz),
            v(j.rpy),
            v(j.axis),
            j.limits.0,
            j.limits.1
        );
    }
    if let Some(t) = tool {
        out += &link("tool");
        out += &format!(
            r#"<joint name="flange" type="fixed"><parent link="l{}"/><child link="tool"/><origin xyz="{}"/></joint>"#,
            joints.len(),
            v(t)
        );
    }
    out + "</robot>"
}
