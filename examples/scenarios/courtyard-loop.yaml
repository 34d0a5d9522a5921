# A closed spline around a courtyard: a kidney-shaped loop that bends inward on one side,
# with a planter inside the bend, a column and two benches outside the loop. Written for
# issue 9 as a scene nobody tuned to (random-start sweeps); start inside, facing a bench.
name: courtyard-loop
description: kidney-shaped closed spline, a planter in its bend, a column and two benches
car: {wheelbase: 0.3, max_steer: 0.6}
path:
  type: spline
  closed: true
  waypoints: [[1.5, 1.5], [4.5, 1.0], [7.5, 1.8], [8.5, 4.0], [7.2, 6.2], [5.0, 5.0],
              [3.0, 6.4], [1.0, 5.2], [0.6, 3.2]]
obstacles:
  - {type: circle, center: [5.0, 3.4], radius: 0.6}          # planter inside the bend
  - {type: circle, center: [9.6, 1.2], radius: 0.3}          # column
  - {type: box, x: 2.2, y: 7.2, width: 1.6, height: 0.4}     # bench, north
  - {type: box, x: -0.9, y: -0.6, width: 0.4, height: 1.4}   # bench, south-west
workspace: {x: [-1.5, 10.5], y: [-1.0, 8.0]}
initial_state: {position: [3.0, 3.0], heading_deg: 200}
local_controller: {nominal_speed: 0.6}
simulation: {duration: 30}
