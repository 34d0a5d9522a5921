# An ellipse track (a = 3, b = 1.5, rotated 0.3 rad) with a cone on the inside; the car
# starts far away, heading away from the track.
name: ellipse-track
description: ellipse a = 3, b = 1.5, rotation 0.3; start far away heading away
car: {wheelbase: 0.3, max_steer: 0.6}
path: {type: ellipse, a: 3.0, b: 1.5, rotation: 0.3}
obstacles:
  - {type: circle, center: [3.4, 1.6], radius: 0.4}
workspace: {x: [-5, 12], y: [-4, 7]}
initial_state: {position: [10, 4], heading_deg: 45}
local_controller: {nominal_speed: 1.0}
simulation: {duration: 30, integrator: adaptive}
