//! What urdf-rs drops: `<transmission>` and the `gazebo_ros_control` plugin.

/// A `<transmission>`: which actuator drives which joint, through which interface.
#[derive(Debug, Clone, PartialEq)]
pub struct Transmission {
    /// `<transmission name>`.
    pub name: String,
    /// `<type>`, e.g. `transmission_interface/SimpleTransmission`.
    pub kind: String,
    /// The joint driven.
    pub joint: String,
    /// `<hardwareInterface>`, e.g. `hardware_interface/EffortJointInterface` (prefix kept).
    pub hardware_interface: String,
    /// `<mechanicalReduction>` of the actuator (1 when absent).
    pub mechanical_reduction: f64,
}

/// The `<gazebo><plugin filename="libgazebo_ros_control.so">` element.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GazeboRosControl {
    /// `<robotNamespace>`, with any leading `/` dropped (`/arm_model` → `arm_model`).
    pub robot_namespace: Option<String>,
}

fn child_text<'a>(node: roxmltree::Node<'a, 'a>, name: &str) -> Option<&'a str> {
    node.children().find(|c| c.has_tag_name(name)).and_then(|c| c.text()).map(str::trim)
}

/// Reads transmissions and the gazebo_ros_control plugin from a URDF document.
pub(crate) fn parse(doc: &roxmltree::Document) -> Result<(Vec<Transmission>, Option<GazeboRosControl>), String> {
    let root = doc.root_element();
    let mut transmissions = Vec::new();
    for t in root.children().filter(|c| c.has_tag_name("transmission")) {
        let name = t.attribute("name").unwrap_or("").to_string();
        let line = doc.text_pos_at(t.range().start).row;
        let joint = t.children().find(|c| c.has_tag_name("joint"));
        let Some(joint) = joint else {
            return Err(format!("line {line}: <transmission name=\"{name}\"> has no <joint>: add <joint name=\"...\">"));
        };
        let joint_name = joint.attribute("name").unwrap_or("").to_string();
        // ROS 1 puts <hardwareInterface> under <joint> (and, older, under <actuator>).
        let hardware_interface = child_text(joint, "hardwareInterface")
            .or_else(|| t.children().find(|c| c.has_tag_name("actuator")).and_then(|a| child_text(a, "hardwareInterface")))
            .unwrap_or("")
            .to_string();
        let reduction = t
            .children()
            .find(|c| c.has_tag_name("actuator"))
            .and_then(|a| child_text(a, "mechanicalReduction"))
            .map(|s| s.parse::<f64>().map_err(|_| format!("line {line}: <transmission name=\"{name}\">: mechanicalReduction `{s}` is not a number")))
            .transpose()?
            .unwrap_or(1.0);
        transmissions.push(Transmission {
            name,
            kind: child_text(t, "type").unwrap_or("").to_string(),
            joint: joint_name,
            hardware_interface,
            mechanical_reduction: reduction,
        });
    }
    let plugin = root
        .children()
        .filter(|c| c.has_tag_name("gazebo"))
        .flat_map(|g| g.children().filter(|c| c.has_tag_name("plugin")))
        .find(|p| p.attribute("filename").is_some_and(|f| f.contains("gazebo_ros_control")));
    let gazebo = plugin.map(|p| GazeboRosControl {
        robot_namespace: child_text(p, "robotNamespace").map(|s| s.trim_matches('/').to_string()).filter(|s| !s.is_empty()),
    });
    Ok((transmissions, gazebo))
}
