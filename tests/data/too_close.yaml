# A box 0.2 m from a unit circle (nearest points (1.2, 0) and (1, 0)); tube 0.25 m.
name: too-close
path: {type: circle, radius: 1.0}
obstacles:
  - {type: box, x: 1.2, y: -0.1, width: 0.2, height: 0.2}
workspace: {x: [-2, 2], y: [-2, 2]}
initial_state: {position: [0.0, -1.5]}
