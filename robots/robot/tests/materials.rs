//! Visual colours: inline, or from a robot-level `<material>` the visual names (as most ROS
//! URDFs write them).

use std::path::Path;

use braco_robot::{Robot, SearchPath};

#[test]
fn a_visual_takes_the_colour_of_the_robot_level_material_it_names() {
    let urdf = r#"<robot name="r">
  <material name="blue"><color rgba="0 0 0.8 1"/></material>
  <link name="a">
    <visual><geometry><box size="1 1 1"/></geometry><material name="blue"/></visual>
    <visual><geometry><box size="1 1 1"/></geometry><material name="red"><color rgba="1 0 0 1"/></material></visual>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
</robot>"#;
    let robot = Robot::from_urdf_str(urdf, Path::new("r.urdf"), Path::new("."), &SearchPath::default(), true).unwrap();
    let colors: Vec<_> = robot.links[0].visuals.iter().map(|v| v.color).collect();
    assert_eq!(colors, vec![Some([0.0, 0.0, 0.8, 1.0]), Some([1.0, 0.0, 0.0, 1.0]), None]);
}
