# arm_model driven by a trajectory controller: `braco launch config/trajectory.launch.yaml`,
# then `python examples/python/follow_trajectory.py`.
robot: arm_model
nodes:
  - name: sim
    node: sim
    params:
      mode: realtime
      tf_rate: 50
      initial: [0.0, 0.3, 0.6]
  - name: controller_manager
    node: controller_manager
    params:
      controllers: arm_model_trajectory.yaml
