# Paper, "Experimental Results", first experiment: circle of radius 1.5 started at its
# centre, the singularity of kappa_0 (every direction is "nearest").
# Boxes are (x, y, width, height) with (x, y) the lower-left corner, as in the
# authors' MATLAB code (GlobalCircle_sim.m: rectangle('Position', U(i, :))).
description: "Paper Fig. 5a: circle r = 1.5, four boxes, start at the centre (kappa_0's singularity) heading 0"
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
  position: [0.0, 0.0]
  heading: 0.0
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
