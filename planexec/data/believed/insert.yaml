# The robot's scene analysis of the bundled scene insert.yaml (seed 0): its
# believed objects, SI units. --hardware none starts the test doubles' world
# model from these without the simulator. Generated: python -c 'from
# planexec.session import write_believed_files; write_believed_files()'
scene: insert.yaml
seed: 0
objects:
- {name: A, size: 0.03175, x: -0.039518, y: 0.016751, z: 0.015875, yaw: 0.153489,
  support: table}
- {name: C, size: 0.05715, x: 0.062479, y: 0.004467, z: 0.028575, yaw: -0.201166,
  support: table}
