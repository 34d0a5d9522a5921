# A lane change y = 0.5 tanh(x - 5) with a parked box beside the road; the car starts
# behind it in the old lane, slightly off the path.
name: lane-change
description: expression path y = 0.5 tanh(x - 5), a parked box beside the road
car: {wheelbase: 0.3, max_steer: 0.6}
path:
  type: expression
  sigma: ["lam", "0.5*tanh(lam - 5)"]
  domain: [-2, 40]
obstacles:
  - {type: box, x: 3.0, y: -1.6, width: 1.5, height: 0.6}   # parked beside the old lane
workspace: {x: [-3, 41], y: [-3, 3]}
initial_state: {position: [-1.0, -1.2], heading_deg: 10}
local_controller: {nominal_speed: 1.0}
simulation: {duration: 30}
