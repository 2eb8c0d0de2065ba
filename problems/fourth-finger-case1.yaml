# Paper 001 (Cornellà & Suárez), Section IV, "Example of Case 1", in the raw wrench form of its table:
# fingers on edges L12, L23, L56 fixed at torques -0.2, 0.5, 1; the fourth on L67 (torque range R_4).
# Paper: R_fc4 = (-inf, -1.7568], Q_f = 0.1826, C23 = 0.4612, Case 1, tau4 = -2.4630 (edge end), Q = 0.0383.
name: fourth-finger-case1
problem: fourth-finger
wrenches:
  - {angle: 0.0, torque: -0.2}
  - {angle: 4.9574, torque: 0.5}
  - {angle: 2.7744, torque: 1.0}
free: {angle: 4.1123, torque_range: [-2.4630, -0.1609]}
expect: {value: 0.0383, tolerance: 1.0e-4}
