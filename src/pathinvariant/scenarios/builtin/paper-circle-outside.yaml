# Paper, "Experimental Results", second experiment: the circle of paper-circle-center
# started from (3.5, -1.2), outside the circle.
# The paper gives no heading. (3.5, -1.2) lies on the workspace edge x1 = 3.5, where
# heading 0 would point out of the workspace, so that a forward-driving car leaves it at
# once; heading pi (facing into the workspace, towards the circle) is used instead.
description: "Paper Fig. 5b: circle r = 1.5, four boxes, start (3.5, -1.2) on the workspace edge, heading pi"
car:
  wheelbase: 0.3    # [m], the authors' code (L = 0.3)
  max_steer: 0.6    # [rad]
path:
  type: circle
  radius: 1.5
  center: [0.0, 0.0]
obstacles:
  - {type: box, x: 1.0, y: 0.0, width: 0.2, height: 0.2}
  - {type: box, x: -0.5, y: 0.5, width: 0.2, height: 0.2}
  - {type: box, x: 0.2, y: 0.6, width: 0.2, height: 0.2}
  - {type: box, x: 2.5, y: 0.0, width: 0.5, height: 0.5}
workspace:
  x: [-3.5, 3.5]
  y: [-2.0, 2.0]
initial_state:
  position: [3.5, -1.2]
  heading: 3.141592653589793
  steer: 0.0
local_controller:
  nominal_speed: 0.5   # [m/s]
  tube: 0.2            # [m]; box 0 lies 0.283 m from the circle
planner:
  target_heading: 0.3  # [rad], the benchmark's setting for the circles
simulation:
  duration: 30.0       # [s]
  integrator: fixed    # sampled-data control at 100 Hz
  control_rate: 100    # [Hz]
