# The robot's scene analysis of the bundled scene default.yaml (seed 0): its
# believed objects, SI units. --hardware none starts the test doubles' world
# model from these without the simulator. Generated: python -c 'from
# planexec.session import write_believed_files; write_believed_files()'
scene: default.yaml
seed: 0
objects:
- {name: A, size: 0.03175, x: -0.039518, y: 0.016751, z: 0.015875, yaw: 0.153489,
  support: table}
- {name: B, size: 0.0381, x: 0.036982, y: 0.00442, z: 0.01905, yaw: -0.201166, support: table}
