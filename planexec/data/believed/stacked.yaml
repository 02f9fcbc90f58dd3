# The robot's scene analysis of the bundled scene stacked.yaml (seed 0): its
# believed objects, SI units. --hardware none starts the test doubles' world
# model from these without the simulator. Generated: python -c 'from
# planexec.session import write_believed_files; write_believed_files()'
scene: stacked.yaml
seed: 0
objects:
- {name: B, size: 0.0381, x: 0.011485, y: 0.004047, z: 0.01905, yaw: -0.195577, support: table}
- {name: A, size: 0.03175, x: 0.012756, y: 0.005483, z: 0.053975, yaw: -0.078993,
  support: B}
