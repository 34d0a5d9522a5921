# Paper, "Simulation Results", Fig. 3 ("CBF-based singularity filter prevents singularity
# point"): kappa_0 alone on a circle, eta2 reference sin(t), barrier delta = 0.02.
# The paper prints no other numbers. The authors' code (simulation/car_sim_clean.m) uses
# r = 1, v = 0.1, L = 0.02 and a start r + 0.6 off the path; with the car of the other
# built-ins (L = 0.3, max steer 0.6 rad) Lemma 1's tube must stay below the minimum
# turning radius 0.4385 m, so the start is 0.2 m outside the circle (tube 0.4 m) and
# v_r = 1 m/s, so that kappa_xi settles before sin(t) turns negative and the speed falls
# to the barrier.
description: "Paper Fig. 3: kappa_0 on the unit circle, eta2_ref = sin(t), barrier delta = 0.02"
car:
  wheelbase: 0.3    # [m]
  max_steer: 0.6    # [rad]
path:
  type: circle
  radius: 1.0
  center: [0.0, 0.0]
initial_state:
  position: [1.2, 0.0]
  heading: 1.5707963267948966   # along the circle (counterclockwise)
  steer: 0.0
local_controller:
  nominal_speed: 1.0            # v_r [m/s]; x5(0) = 0
  eta2_reference: "sin(t)"
  barrier_delta: 0.02
  tube: 0.4                     # [m]
  alpha: 0.9
simulation:
  duration: 20.0
