//! What urdf-rs drops: `<transmission>`, `<ros2_control>` and the `gazebo_ros_control`
//! (or `gazebo_ros2_control`, `gz_ros2_control`) plugin.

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

/// The `<gazebo><plugin filename="libgazebo_ros_control.so">` element (ROS 1), or its ROS 2
/// twins `libgazebo_ros2_control.so` and `gz_ros2_control-system`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GazeboRosControl {
    /// `<robotNamespace>` (ROS 1) or `<ros><namespace>` (ROS 2), with any leading `/`
    /// dropped (`/arm_model` → `arm_model`).
    pub robot_namespace: Option<String>,
    /// `<parameters>` (ROS 2): the controller YAML file, as the expanded URDF names it.
    pub parameters: Option<String>,
}

/// A `<ros2_control>` block: ROS 2's declaration of a robot's hardware interface.
#[derive(Debug, Clone, PartialEq)]
pub struct Ros2Control {
    /// `<ros2_control name>`.
    pub name: String,
    /// `<ros2_control type>`: `system`, `actuator` or `sensor`.
    pub kind: String,
    /// `<hardware><plugin>` (e.g. `gazebo_ros2_control/GazeboSystem`, `mock_components/GenericSystem`).
    pub plugin: Option<String>,
    /// Its `<joint>` elements, in file order.
    pub joints: Vec<Ros2ControlJoint>,
    /// Line of the element in the file.
    pub line: usize,
}

/// A `<joint>` of a `<ros2_control>` block.
#[derive(Debug, Clone, PartialEq)]
pub struct Ros2ControlJoint {
    /// The joint.
    pub name: String,
    /// `<command_interface name>`s: `position`, `velocity`, `effort`.
    pub command_interfaces: Vec<String>,
    /// `<state_interface name>`s.
    pub state_interfaces: Vec<String>,
    /// `<state_interface name="position"><param name="initial_value">`, rad or m.
    pub initial_position: Option<f64>,
    /// Line of the element in the file.
    pub line: usize,
}

/// Everything this module reads.
pub(crate) struct Extras {
    pub transmissions: Vec<Transmission>,
    pub gazebo_ros_control: Option<GazeboRosControl>,
    pub ros2_control: Vec<Ros2Control>,
}

fn child_text<'a>(node: roxmltree::Node<'a, 'a>, name: &str) -> Option<&'a str> {
    node.children().find(|c| c.has_tag_name(name)).and_then(|c| c.text()).map(str::trim)
}

/// Reads transmissions, ros2_control blocks and the gazebo_ros_control plugin from a URDF document.
pub(crate) fn parse(doc: &roxmltree::Document<'_>) -> Result<Extras, String> {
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
            .map(|s| {
                s.parse::<f64>()
                    .map_err(|_| format!("line {line}: <transmission name=\"{name}\">: mechanicalReduction `{s}` is not a number"))
            })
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
        .find(|p| p.attribute("filename").is_some_and(|f| f.contains("gazebo_ros_control") || f.contains("ros2_control")));
    let gazebo_ros_control = plugin.map(|p| {
        let ros2_namespace = p.children().find(|c| c.has_tag_name("ros")).and_then(|r| child_text(r, "namespace"));
        GazeboRosControl {
            robot_namespace: child_text(p, "robotNamespace")
                .or(ros2_namespace)
                .map(|s| s.trim_matches('/').to_string())
                .filter(|s| !s.is_empty()),
            parameters: child_text(p, "parameters").map(str::to_string),
        }
    });
    let line_of = |n: roxmltree::Node<'_, '_>| doc.text_pos_at(n.range().start).row as usize;
    let ros2_control = root
        .children()
        .filter(|c| c.has_tag_name("ros2_control"))
        .map(|block| Ros2Control {
            name: block.attribute("name").unwrap_or("").to_string(),
            kind: block.attribute("type").unwrap_or("system").to_string(),
            plugin: block.children().find(|c| c.has_tag_name("hardware")).and_then(|h| child_text(h, "plugin")).map(str::to_string),
            joints: block
                .children()
                .filter(|c| c.has_tag_name("joint"))
                .map(|j| {
                    let names = |tag: &str| {
                        j.children()
                            .filter(|c| c.has_tag_name(tag))
                            .filter_map(|c| c.attribute("name"))
                            .map(str::to_string)
                            .collect::<Vec<_>>()
                    };
                    let initial_position = j
                        .children()
                        .filter(|c| c.has_tag_name("state_interface") && c.attribute("name") == Some("position"))
                        .flat_map(|c| c.children().filter(|p| p.has_tag_name("param") && p.attribute("name") == Some("initial_value")))
                        .find_map(|p| p.text()?.trim().parse::<f64>().ok());
                    Ros2ControlJoint {
                        name: j.attribute("name").unwrap_or("").to_string(),
                        command_interfaces: names("command_interface"),
                        state_interfaces: names("state_interface"),
                        initial_position,
                        line: line_of(j),
                    }
                })
                .collect(),
            line: line_of(block),
        })
        .collect();
    Ok(Extras { transmissions, gazebo_ros_control, ros2_control })
}
