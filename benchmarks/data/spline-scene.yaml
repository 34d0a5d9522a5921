# Benchmark scene (issue 13): paper-sinusoid with its path replaced by a quintic spline
# through 25 waypoints of y2 = sin(y1), y1 = 0, 25/24, ..., 25 (what most users have: waypoints).
description: "Spline scene: 25 waypoints on y2 = sin(y1), three boxes, start (1, 5) heading 0"
car:
  wheelbase: 0.3    # [m]
  max_steer: 0.6    # [rad]
path:
  type: spline
  waypoints: [[0, 0], [1.04167, 0.863247], [2.08333, 0.871503], [3.125, 0.0165919], [4.16667, -0.854753], [5.20833, -0.87952], [6.25, -0.0331792], [7.29167, 0.846023], [8.33333, 0.887294], [9.375, 0.0497574], [10.4167, -0.837061], [11.4583, -0.894824], [12.5, -0.0663219], [13.5417, 0.827868], [14.5833, 0.902108], [15.625, 0.0828681], [16.6667, -0.818447], [17.7083, -0.909143], [18.75, -0.0993915], [19.7917, 0.808801], [20.8333, 0.915928], [21.875, 0.115888], [22.9167, -0.798932], [23.9583, -0.922461], [25, -0.132352]]
obstacles:
  - {type: box, x: 1.0, y: 2.0, width: 0.5, height: 0.5}
  - {type: box, x: 3.0, y: 2.5, width: 0.5, height: 0.5}
  - {type: box, x: 4.0, y: 1.0, width: 0.5, height: 0.5}
workspace:
  x: [-1.0, 26.0]
  y: [-3.0, 6.0]
initial_state:
  position: [1.0, 5.0]
  heading: 0.0
  steer: 0.0
local_controller:
  nominal_speed: 0.5   # [m/s]
simulation:
  duration: 40.0       # [s]
  integrator: fixed
  dt: 0.005            # [s]
