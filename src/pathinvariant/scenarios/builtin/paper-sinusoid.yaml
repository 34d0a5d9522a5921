# Paper, "Simulation Results", Fig. 4: the sinusoid y2 = sin(y1) behind three boxes.
# Boxes are (x, y, width, height) with (x, y) the lower-left corner, as in the
# authors' MATLAB code (rectangle('Position', [x y w h])).
description: "Paper Fig. 4: sinusoid y2 = sin(y1), y1 in [0, 25], three boxes, start (1, 5) heading 0"
car:
  wheelbase: 0.3    # [m], the authors' code (L = 0.3)
  max_steer: 0.6    # [rad]
path:
  type: sinusoid
  amplitude: 1.0
  wavenumber: 1.0
  x_range: [0.0, 25.0]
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
  nominal_speed: 0.5   # [m/s]; slow enough that the run ends well before y1 = 25
simulation:
  duration: 40.0       # [s]
  integrator: fixed    # sampled-data control at 100 Hz (the default rate); the
  control_rate: 100    # sampled-data kappa_0 (the default) converges at 20 Hz too. The
                       # emulated law (sampled: emulation) leaves ~1e-6 m at 100 Hz here
