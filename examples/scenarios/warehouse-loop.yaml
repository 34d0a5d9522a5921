# A loop between shelves: a closed spline around two rows of shelves; the car starts
# outside the loop, at the loading dock, facing the wall.
name: warehouse-loop
description: closed spline around two shelves, start at the dock facing away
car: {wheelbase: 0.3, max_steer: 0.6}
path:
  type: spline
  closed: true
  waypoints: [[2, 2], [6, 1.6], [10, 2], [11.2, 4], [10, 6], [6, 6.4], [2, 6], [0.8, 4]]
obstacles:
  - {type: box, x: 3.0, y: 3.3, width: 2.5, height: 0.6}   # shelf row 1
  - {type: box, x: 6.5, y: 3.7, width: 2.5, height: 0.6}   # shelf row 2
  - {type: box, x: 12.4, y: 0.0, width: 0.6, height: 1.2}  # pallet by the dock
workspace: {x: [-1, 14], y: [-1, 8]}
initial_state: {position: [12.5, 6.8], heading_deg: 45}
local_controller: {nominal_speed: 0.8}
simulation: {duration: 25}
