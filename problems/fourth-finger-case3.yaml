# Paper 001 (Cornellà & Suárez), Section IV, "Example of Case 3", raw wrench form:
# fingers on edges L12, L56, L78 fixed at torques 0.2, 1, 0.4; the fourth on L67.
# Paper: R_fc4 = [-2.8409, -0.4430], Q_f = 0.4665, C12 = 0.1826, Case 3, tau4 = -0.9386, Q = 0.1674.
name: fourth-finger-case3
problem: fourth-finger
wrenches:
  - {angle: 0.0, torque: 0.2}
  - {angle: 2.7744, torque: 1.0}
  - {angle: 1.5708, torque: 0.4}
free: {angle: 4.1123, torque_range: [-2.4630, -0.1609]}
expect: {value: 0.1674, tolerance: 1.0e-4}
