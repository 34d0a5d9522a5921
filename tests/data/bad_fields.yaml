path: {type: sinusoid, amplitude: 1.0, x_range: [0, 10]}
car: {wheelbase: 0.3, max_ster: 0.5}
obstacles:
  - {type: box, x: 1, y: 2, width: 0.5, height: 0.5}
  - {type: circle, center: [3, 3], radius: 0.5}
  - {type: box, x: 4, y: 1, width: -1, height: 0.5}
initial_state: {position: [1, 5], heading: north}
