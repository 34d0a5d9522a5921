# A run in a mapped warehouse: obstacles from a ROS map_server occupancy grid
# (warehouse.yaml / warehouse.pgm, 5 cm cells) plus one box placed by hand.
# The car starts in the bottom aisle, below the shelves, and must reach the path
# through a gap between them.
description: "Warehouse map (map_server, 240 x 160 cells at 5 cm) + a box; start in the bottom aisle"
path:
  type: sinusoid
  amplitude: 0.6
  wavenumber: 0.8
  offset: 4.0
  x_range: [1.0, 11.0]
obstacles:
  map: warehouse.yaml       # relative to this file
  unknown: occupied         # unmapped cells (and outside the map) are obstacles
  shapes:
    - {type: box, x: 6.2, y: 2.4, width: 0.4, height: 0.4}
initial_state:
  position: [1.5, 0.7]
  heading: 0.0
  steer: 0.0
local_controller:
  nominal_speed: 0.5
simulation:
  duration: 18.0
