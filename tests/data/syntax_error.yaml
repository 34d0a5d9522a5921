path:
  type: circle
  radius: [1.0,
initial_state: {position: [0, 0]}
