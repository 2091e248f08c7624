# The UR5 at a table with a box on it: `braco launch config/ur5_plan.launch.yaml`, then
# `python examples/python/plan_around.py`. The kinematics node plans around the scene
# (`plan`, `plan/goal`, `scene/add|move|remove`), and its ik/goal and fk/goal avoid it too.
robot: ur5
nodes:
  - name: sim
    node: sim
    params:
      mode: realtime
      initial: [0.9, -1.2, 1.5, -1.87, -1.57, 0.0]
  - name: controller_manager
    node: controller_manager
  - name: kinematics
    node: kinematics
    params:
      scene: ur5_table.scene.yaml
