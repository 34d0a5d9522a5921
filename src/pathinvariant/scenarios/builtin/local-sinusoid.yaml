# kappa_0 alone on the paper's sinusoid y2 = sin(y1) (the path of Fig. 4), started
# 0.15 m above it, driving at 0.5 m/s along the path (speed_reference in m/s, converted
# through |sigma'(lam)| at the projection).
description: "kappa_0 on the sinusoid y2 = sin(y1), 0.5 m/s along the path, start 0.15 m off"
car:
  wheelbase: 0.3    # [m]
  max_steer: 0.6    # [rad]
path:
  type: sinusoid
  amplitude: 1.0
  wavenumber: 1.0
  x_range: [0.0, 25.0]
initial_state:
  position: [1.0, 0.9914709848078965]   # sin(1) + 0.15
  heading: 0.5
  steer: 0.0
local_controller:
  nominal_speed: 0.5            # v_r [m/s]
  speed_reference: 0.5          # [m/s] along the path
  barrier_delta: 0.02
  tube: 0.35                    # [m]
simulation:
  duration: 30.0
  control_rate: 200  # Hz; the sampled-data kappa_0 (the default) converges at 20 Hz too
