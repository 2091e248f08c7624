//! The built-in robots load, match the paper, and their meshes match their inertials.

use braco_robot::{mesh::TriMesh, Geometry, JointKind, Robot};

/// The arm_model meshes: (file, radius m, length m). Written in millimetres.
const ARM_MODEL_MESHES: &[(&str, f64, f64)] = &[("link_00.stl", 0.35, 0.4), ("link_01.stl", 0.1, 1.0), ("link_02.stl", 0.08, 0.8)];
const SEGMENTS: u32 = 64;

#[test]
fn arm_model_meshes_are_the_ones_the_generator_writes() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../descriptions/arm_model/meshes");
    for (file, r, h) in ARM_MODEL_MESHES {
        let path = dir.join(file);
        let mesh = TriMesh::cylinder(*r, *h, SEGMENTS);
        if std::env::var_os("BRACO_BLESS").is_some() {
            mesh.write_stl(&path, 0.001).unwrap();
        }
        let tmp = std::env::temp_dir().join(format!("braco-gen-{}-{file}", std::process::id()));
        mesh.write_stl(&tmp, 0.001).unwrap();
        let same = std::fs::read(&tmp).unwrap() == std::fs::read(&path).unwrap_or_default();
        std::fs::remove_file(&tmp).ok();
        assert!(same, "{} differs from TriMesh::cylinder({r}, {h}, {SEGMENTS}): run with BRACO_BLESS=1", path.display());
    }
}

#[test]
fn arm_model_is_the_papers_arm() {
    let robot = Robot::builtin("arm_model").unwrap();
    assert_eq!(robot.name, "arm_model");
    assert_eq!(robot.movable_joint_names(), ["base_to_00", "00_to_01", "01_to_02"]);
    let base = &robot.links[robot.link_id("base_link").unwrap()];
    let inertial = base.inertial.as_ref().unwrap();
    assert_eq!(inertial.mass, 1024.0);
    assert_eq!(inertial.inertia[(0, 0)], 170.667);
    let j = robot.joint("base_to_00").unwrap();
    assert_eq!(j.kind, JointKind::Revolute);
    assert_eq!(j.axis.into_inner(), nalgebra::Vector3::z());
    assert_eq!(j.origin.translation.vector.z, 0.5);
    // The paper's URDF writes its limits as ±3.14, not π.
    #[allow(clippy::approx_constant)]
    let paper = (-3.14, 3.14, 1000.0, 0.5);
    assert_eq!((j.limits.lower, j.limits.upper, j.limits.effort, j.limits.velocity), paper);
    let link_00 = &robot.links[robot.link_id("link_00").unwrap()];
    assert_eq!(link_00.inertial.as_ref().unwrap().mass, 157.633);
    assert_eq!(robot.transmissions.len(), 3);
    assert!(robot.transmissions.iter().all(|t| t.hardware_interface == "hardware_interface/EffortJointInterface"));
    assert_eq!(robot.gazebo_ros_control.as_ref().unwrap().robot_namespace.as_deref(), Some("arm_model"));
    assert_eq!(robot.links[robot.end_effector()].name, "ee_link");
}

#[test]
fn arm_model_mesh_mass_properties_match_its_urdf_within_one_percent() {
    let robot = Robot::builtin("arm_model").unwrap();
    for name in ["link_00", "link_01", "link_02"] {
        let link = &robot.links[robot.link_id(name).unwrap()];
        let inertial = link.inertial.as_ref().unwrap();
        let Geometry::Mesh { mesh, scale, .. } = &link.visuals[0].geometry else { panic!("{name} has no mesh") };
        assert_eq!(*scale, [0.001; 3]);
        let m = mesh.mass_properties(1024.0);
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(rel(m.mass, inertial.mass) < 0.01, "{name}: mesh mass {} vs URDF {}", m.mass, inertial.mass);
        for k in 0..3 {
            assert!(
                rel(m.inertia[(k, k)], inertial.inertia[(k, k)]) < 0.01,
                "{name}: I[{k}{k}] {} vs {}",
                m.inertia[(k, k)],
                inertial.inertia[(k, k)]
            );
        }
        assert!((m.center_of_mass - nalgebra::Point3::from(inertial.origin.translation.vector)).norm() < 1e-3);
    }
}

#[test]
fn ur5_and_panda_load_with_six_and_seven_joints() {
    let ur5 = Robot::builtin("ur5").unwrap();
    assert_eq!(ur5.movable_joints().len(), 6);
    assert_eq!(ur5.links[ur5.end_effector()].name, "tool0");
    assert!((ur5.total_mass() - (3.7 + 8.393 + 2.275 + 1.219 + 1.219 + 0.1879)).abs() < 1e-9);
    let panda = Robot::builtin("panda").unwrap();
    assert_eq!(panda.movable_joints().len(), 7);
    assert_eq!(panda.links[panda.end_effector()].name, "panda_link8");
}

#[test]
fn a_built_in_robot_loads_from_any_folder() {
    let dir = std::env::temp_dir().join(format!("braco-cwd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::env::set_current_dir(&dir).unwrap();
    assert!(Robot::load("arm_model").is_ok());
    let e = Robot::load("arm_modle").unwrap_err().to_string();
    assert!(e.contains("arm_model, ur5, panda"), "{e}");
}

#[test]
fn the_panda_starts_at_frankas_ready_pose_inside_its_limits_and_the_others_at_zero() {
    use std::f64::consts::FRAC_PI_4;
    let panda = Robot::builtin("panda").unwrap();
    let q = panda.initial_positions();
    let ready = [0.0, -FRAC_PI_4, 0.0, -3.0 * FRAC_PI_4, 0.0, 2.0 * FRAC_PI_4, FRAC_PI_4];
    assert_eq!(q.len(), 7);
    assert!(q.iter().zip(ready).all(|(a, b)| (a - b).abs() < 1e-9), "{q:?}");
    for (&j, v) in panda.movable_joints().iter().zip(&q) {
        let l = &panda.joints[j].limits;
        assert!((l.lower..=l.upper).contains(v), "{} at {v} outside [{}, {}]", panda.joints[j].name, l.lower, l.upper);
    }
    assert!(Robot::builtin("ur5").unwrap().initial_positions().is_empty());
    assert!(Robot::builtin("arm_model").unwrap().initial_positions().is_empty());
}

/// The expanded URDF is the same text every time, with each element's attributes in the
/// source's order (as ROS's xacro writes them): a description can be diffed, and a ROS 2 tool
/// that compares `robot_description` strings sees one.
#[test]
fn the_expanded_urdf_is_the_same_text_every_time_in_the_source_s_attribute_order() {
    let texts: Vec<String> = (0..4).map(|_| Robot::builtin("arm_model").unwrap().urdf).collect();
    assert!(texts.iter().all(|t| t == &texts[0]), "the expanded URDF changed from one load to the next");
    assert!(texts[0].contains(r#"<origin rpy="0 0 0" xyz="0 0 0.5"/>"#), "{}", &texts[0][..texts[0].len().min(3000)]);
    assert!(texts[0].contains(r#"<inertia ixx="170.667" ixy="0" ixz="0" iyy="170.667" iyz="0" izz="170.667"/>"#));
}
