# The shortest valid scenario: a path and a start; everything else has defaults.
path: {type: circle, radius: 1.0}
initial_state: {position: [2.0, 0.0], heading_deg: 90}
