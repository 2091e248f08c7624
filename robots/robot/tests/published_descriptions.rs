//! Descriptions in the forms they are published in (the example package
//! `examples/descriptions/gripper_arm`, written for these tests): COLLADA, OBJ and STL meshes,
//! xacro with `load_yaml` and args, `$(find)` of its own package, `<ros2_control>`, a mimic
//! finger, a massless tool frame, an open mesh, an identified inertia. Each loads; what is
//! wrong is a warning that says what braco does instead, never an error that stops it.

use std::path::{Path, PathBuf};

use braco_robot::{Geometry, MeshFormat, Robot, SearchPath, Stops, TriMesh};

fn package() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/descriptions/gripper_arm")
}

fn gripper_arm(args: &[(&str, &str)]) -> Robot {
    let args: Vec<(String, String)> = args.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    // No search path: $(find) and package:// find the package above the file, by package.xml.
    Robot::from_file_with_args(&package().join("urdf/gripper_arm.urdf.xacro"), &SearchPath::default(), &args)
        .unwrap_or_else(|e| panic!("{e}"))
}

fn mesh_of(robot: &Robot, link: &str) -> (std::sync::Arc<TriMesh>, Vec<braco_robot::MeshPart>, MeshFormat) {
    let l = &robot.links[robot.link_id(link).unwrap()];
    match &l.visuals[0].geometry {
        Geometry::Mesh { mesh, parts, format, .. } => (mesh.clone(), parts.clone(), *format),
        other => panic!("{link}'s visual is {other:?}"),
    }
}

fn bounds(mesh: &TriMesh) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in &mesh.vertices {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    (lo, hi)
}

fn close(a: [f64; 3], b: [f64; 3]) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-6)
}

#[test]
fn the_gripper_arm_loads_with_warnings_for_its_open_mesh_and_its_identified_inertia() {
    let robot = gripper_arm(&[]);
    let warnings: Vec<String> = robot.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(robot.warnings.len(), 2, "{warnings:#?}");
    assert!(robot.warnings.iter().all(|w| w.stops == Stops::Nothing), "{warnings:#?}");
    assert!(warnings.iter().any(|w| w.contains("forearm.stl") && w.contains("not closed: 3 edge(s)")), "{warnings:#?}");
    let inertia = warnings.iter().find(|w| w.contains("<link name=\"upper_arm\">")).expect("the upper arm's inertia warning");
    assert!(inertia.contains("triangle inequality by 8.0 %") && inertia.contains("balanceinertia"), "{inertia}");
    assert!(robot.simulation_problems().is_empty());
}

#[test]
fn load_yaml_parameters_and_find_of_the_own_package_expand() {
    let robot = gripper_arm(&[]);
    // base_height 0.1 and shoulder_height 0.3 from config/arm.yaml.
    let j2 = robot.joint("joint2").unwrap();
    assert!((j2.origin.translation.vector.z - 0.3).abs() < 1e-12);
    let upper = &robot.links[robot.link_id("upper_arm").unwrap()];
    assert_eq!(upper.inertial.as_ref().unwrap().mass, 0.9);
    let params = robot.gazebo_ros_control.as_ref().and_then(|g| g.parameters.clone()).unwrap();
    assert!(Path::new(&params).is_file() && params.ends_with("config/controllers.yaml"), "{params}");
}

#[test]
fn the_mimic_finger_is_no_joint_of_its_own_and_the_tip_is_the_tool_frame_not_a_finger() {
    let robot = gripper_arm(&[]);
    assert_eq!(robot.movable_joint_names(), ["joint1", "joint2", "joint3", "finger_left_joint"]);
    let mimics: Vec<&str> = robot.mimic_joints().iter().map(|&j| robot.joints[j].name.as_str()).collect();
    assert_eq!(mimics, ["finger_right_joint"]);
    let (leader, multiplier, offset) = robot.mimic_leader(robot.joint_id("finger_right_joint").unwrap());
    assert_eq!((robot.joints[leader].name.as_str(), multiplier, offset), ("finger_left_joint", 1.0, 0.0));
    assert_eq!(robot.links[robot.arm_end()].name, "hand");
    assert_eq!(robot.links[robot.end_effector()].name, "tool0");
    // The massless tool frame is a frame, not a body.
    assert!(robot.links[robot.link_id("tool0").unwrap()].inertial.is_none());
    let tips: Vec<&str> = robot.tip_candidates().iter().map(|(l, _)| robot.links[*l].name.as_str()).collect();
    assert_eq!(tips[0], "tool0");
    assert!(tips.contains(&"finger_left") && tips.contains(&"finger_right"), "{tips:?}");
}

#[test]
fn a_xacro_arg_on_the_command_line_leaves_the_gripper_off() {
    let robot = gripper_arm(&[("hand", "false")]);
    assert_eq!(robot.movable_joint_names(), ["joint1", "joint2", "joint3"]);
    assert!(robot.link_id("finger_left").is_none());
    assert_eq!(robot.links[robot.end_effector()].name, "tool0");
}

#[test]
fn ros2_control_declares_each_joints_interfaces_and_initial_position() {
    let robot = gripper_arm(&[]);
    let [block] = robot.ros2_control.as_slice() else { panic!("{:?}", robot.ros2_control) };
    assert_eq!((block.name.as_str(), block.kind.as_str()), ("GripperArmSystem", "system"));
    assert_eq!(block.plugin.as_deref(), Some("gazebo_ros2_control/GazeboSystem"));
    let names: Vec<&str> = block.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["joint1", "joint2", "joint3", "finger_left_joint"]);
    assert_eq!(block.joints[1].command_interfaces, ["position"]);
    assert_eq!(block.joints[1].state_interfaces, ["position", "velocity"]);
    assert_eq!(block.joints.iter().map(|j| j.initial_position).collect::<Vec<_>>(), [Some(0.0), Some(0.3), Some(0.6), None]);
}

#[test]
fn a_collada_mesh_is_in_metres_placed_by_its_node_transforms_with_its_colours() {
    let robot = gripper_arm(&[]);
    let (mesh, parts, format) = mesh_of(&robot, "base_link");
    assert_eq!(format, MeshFormat::Collada);
    // 200 x 200 x 80 mm plinth and a 120 x 120 x 20 mm cap, stacked by their nodes from z = 0.
    let (lo, hi) = bounds(&mesh);
    assert!(close(lo, [-0.1, -0.1, 0.0]) && close(hi, [0.1, 0.1, 0.1]), "{lo:?} {hi:?}");
    let mut colors: Vec<_> = parts.iter().map(|p| p.color).collect();
    colors.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(colors, [Some([0.15, 0.35, 0.8, 1.0]), Some([0.95, 0.5, 0.1, 1.0])]);
    let cap = parts.iter().find(|p| p.color == Some([0.95, 0.5, 0.1, 1.0])).unwrap();
    let cap: Vec<f64> = cap.triangles.clone().flat_map(|t| mesh.triangles[t]).map(|v| mesh.vertices[v as usize].z).collect();
    assert!(cap.iter().all(|z| (0.08 - 1e-9..=0.1 + 1e-9).contains(z)), "{cap:?}");
    let file = TriMesh::read(&package().join("meshes/base.dae"), [1.0; 3]).unwrap();
    assert_eq!(file.up_axis.as_deref(), Some("Z_UP"));
    assert_eq!(file.mesh.open_edges(), 0, "each box is closed");
}

#[test]
fn an_obj_mesh_keeps_its_mtl_colour_and_an_stl_its_urdf_scale() {
    let robot = gripper_arm(&[]);
    let (mesh, parts, format) = mesh_of(&robot, "upper_arm");
    assert_eq!(format, MeshFormat::Obj);
    assert_eq!(parts[0].color.map(|c| c.map(|v| (v * 100.0).round() / 100.0)), Some([0.6, 0.6, 0.65, 1.0]));
    assert!(close(bounds(&mesh).1, [0.03, 0.03, 0.25]));
    let (stl, _, format) = mesh_of(&robot, "forearm");
    assert_eq!(format, MeshFormat::Stl);
    assert!(close(bounds(&stl).1, [0.025, 0.025, 0.2]), "{:?}", bounds(&stl));
}

#[test]
fn strict_turns_every_warning_into_an_error() {
    let e = gripper_arm(&[]).strict().unwrap_err().to_string();
    assert!(e.contains("2 problem(s)") && e.contains("forearm.stl"), "{e}");
}

/// A folder with one robot file and any meshes, for the bad-input cases.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("braco-published-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const ONE_LINK: &str = r#"<robot name="r">
  <link name="base"><visual><geometry><mesh filename="MESH"/></geometry></visual>
    <collision><geometry><mesh filename="MESH"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
</robot>"#;

fn with_mesh(name: &str, file: &str, bytes: &[u8]) -> (Result<Robot, braco_robot::RobotError>, PathBuf) {
    let dir = scratch(name);
    std::fs::write(dir.join(file), bytes).unwrap();
    let urdf = dir.join("r.urdf");
    std::fs::write(&urdf, ONE_LINK.replace("MESH", file)).unwrap();
    (Robot::from_file(&urdf, &SearchPath::default()), dir)
}

#[test]
fn a_bad_mesh_is_a_warning_naming_the_file_and_what_is_wrong_and_the_rest_loads() {
    let dae_without_geometry = br##"<?xml version="1.0"?><COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
        <asset><unit meter="1"/></asset><library_visual_scenes><visual_scene id="s"/></library_visual_scenes>
        <scene><instance_visual_scene url="#s"/></scene></COLLADA>"##;
    let mut truncated = b"cut".repeat(27).to_vec();
    truncated.truncate(80);
    truncated.extend(12u32.to_le_bytes());
    truncated.extend([0u8; 50 * 5]);
    let mut stl = truncated.clone();
    stl[80..84].copy_from_slice(&5u32.to_le_bytes());
    let cases: [(&str, &str, &[u8], &str); 4] = [
        ("empty_dae", "part.dae", dae_without_geometry, "it has no triangles"),
        ("truncated", "part.stl", &truncated, "truncated: its header says 12 triangles, the file holds 5"),
        ("stl_named_dae", "part.dae", &stl, "named as COLLADA but its content is STL"),
        ("not_a_mesh", "part.obj", b"\x00\xffbinary nonsense", "not a readable OBJ file"),
    ];
    for (name, file, bytes, expect) in cases {
        let (robot, dir) = with_mesh(name, file, bytes);
        let robot = robot.unwrap_or_else(|e| panic!("{name}: a bad mesh must not stop loading: {e}"));
        let w: Vec<String> = robot.warnings.iter().map(|w| w.to_string()).collect();
        assert_eq!(w.len(), 2, "{name}: the visual and the collision: {w:#?}");
        assert!(w.iter().all(|w| w.contains(file) && w.contains(expect)), "{name}: {w:#?}");
        assert!(w[0].contains("box is drawn in its place") && w[1].contains("collision shape is left out"), "{name}: {w:#?}");
        std::fs::remove_dir_all(dir).ok();
    }
}

#[test]
fn a_y_up_collada_mesh_is_taken_as_rviz_takes_it_not_rotated() {
    let text = std::fs::read_to_string(package().join("meshes/base.dae")).unwrap().replace("Z_UP", "Y_UP");
    let file = TriMesh::from_bytes(text.as_bytes(), Path::new("y_up.dae"), [1.0; 3]).unwrap();
    assert_eq!(file.up_axis.as_deref(), Some("Y_UP"));
    let (lo, hi) = bounds(&file.mesh);
    assert!(close(lo, [-0.1, -0.1, 0.0]) && close(hi, [0.1, 0.1, 0.1]), "{lo:?} {hi:?}");
}

#[test]
fn a_mirroring_scale_keeps_the_triangles_facing_out() {
    let path = package().join("meshes/upper_arm.obj");
    let plain = TriMesh::read(&path, [1.0; 3]).unwrap().mesh.mass_properties(1000.0);
    let mirrored = TriMesh::read(&path, [-1.0, 1.0, 1.0]).unwrap().mesh;
    // The divergence-theorem volume is positive only with outward triangles.
    let signed: f64 = mirrored
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mirrored.vertices[i as usize].coords);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum();
    assert!(signed > 0.0 && (signed - plain.volume).abs() < 1e-12, "{signed} vs {}", plain.volume);
}

#[test]
fn mimic_mistakes_and_a_missing_xacro_arg_name_the_element_and_the_fix() {
    let mimic = |joint: &str| {
        format!(
            r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/>{joint}</joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="c"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/><mimic joint="j1"/></joint>
</robot>"#
        )
    };
    let load = |text: String| Robot::from_urdf_str(&text, Path::new("r.urdf"), Path::new("."), &SearchPath::default(), true);
    let cycle = load(mimic(r#"<mimic joint="j2"/>"#)).unwrap_err().to_string();
    assert!(
        cycle.contains("line 2")
            && cycle.contains("<joint name=\"j1\">")
            && cycle.contains("comes back to itself")
            && cycle.contains("remove its <mimic>"),
        "{cycle}"
    );
    let missing = load(mimic(r#"<mimic joint="nothere"/>"#)).unwrap_err().to_string();
    assert!(missing.contains("it mimics `nothere`, which is not a joint of this robot; fix <mimic joint"), "{missing}");

    let dir = scratch("arg");
    let xacro = dir.join("a.urdf.xacro");
    std::fs::write(&xacro, r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:arg name="size"/><link name="a"><visual><geometry><box size="$(arg size) 1 1"/></geometry></visual></link></robot>"#).unwrap();
    let e = Robot::from_file(&xacro, &SearchPath::default()).unwrap_err().to_string();
    assert!(e.contains("a.urdf.xacro") && e.contains("size") && e.contains("NAME:=VALUE"), "{e}");
    let args = [("size".to_string(), "0.5".to_string())];
    assert!(Robot::from_file_with_args(&xacro, &SearchPath::default(), &args).is_ok());
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_package_that_find_does_not_find_is_a_warning_and_the_rest_loads() {
    let dir = scratch("nofind");
    let xacro = dir.join("a.urdf.xacro");
    std::fs::write(
        &xacro,
        r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="a"/>
  <gazebo><plugin filename="libgazebo_ros2_control.so" name="g"><parameters>$(find other_pkg)/config/c.yaml</parameters></plugin></gazebo></robot>"#,
    )
    .unwrap();
    let robot = Robot::from_file(&xacro, &SearchPath::default()).unwrap_or_else(|e| panic!("{e}"));
    let w = robot.warnings[0].to_string();
    assert!(w.contains("$(find other_pkg)") && w.contains("BRACO_ROBOT_PATH"), "{w}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_massless_moving_link_stops_only_the_simulator_naming_the_link() {
    let text = r#"<robot name="r"><link name="a"/><link name="b"><inertial><mass value="-1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let robot =
        Robot::from_urdf_str(text, Path::new("r.urdf"), Path::new("."), &SearchPath::default(), true).expect("kinematics needs no mass");
    let e = robot.fit_for_simulation().unwrap_err().to_string();
    assert!(e.contains("the simulator cannot use it") && e.contains("<link name=\"b\">") && e.contains("mass is -1 kg"), "{e}");
}

#[test]
fn a_package_uri_of_a_folder_beside_the_file_and_a_mimic_on_a_fixed_joint_load_as_vamps_panda_does() {
    // VAMP's panda.urdf: `package://meshes/...` with a `meshes/` folder beside it and no
    // package of that name; `<mimic>` on its fixed finger joints.
    let dir = scratch("beside");
    std::fs::create_dir_all(dir.join("meshes/collision")).unwrap();
    TriMesh::cylinder(0.05, 0.2, 12).write_stl(&dir.join("meshes/collision/link.stl"), 1.0).unwrap();
    let urdf = dir.join("r.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="a"><collision><geometry><mesh filename="package://meshes/collision/link.stl"/></geometry></collision></link>
  <link name="f1"/><link name="f2"/>
  <joint name="j1" type="fixed"><parent link="a"/><child link="f1"/></joint>
  <joint name="j2" type="fixed"><parent link="a"/><child link="f2"/><mimic joint="j1"/></joint></robot>"#,
    )
    .unwrap();
    let robot = Robot::from_file(&urdf, &SearchPath::default()).unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(robot.links[0].collisions[0].geometry, Geometry::Mesh { .. }), "the mesh beside the file is read");
    let w: Vec<String> = robot.warnings.iter().map(|w| w.to_string()).collect();
    assert!(w.iter().any(|w| w.contains("<joint name=\"j2\">") && w.contains("does not move")), "{w:?}");
    assert!(robot.joints[1].mimic.is_none());
    std::fs::remove_dir_all(dir).ok();
}
