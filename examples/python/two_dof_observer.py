"""The lesson's 2-DOF joint-space observer, in Python (mirrors crates/luenberger/examples/two_dof_observer.rs).

Two decoupled damped double integrators (d = 1, b = 5), both joint positions measured, 1 kHz ZOH,
observer poles 0.3, 0.35, 0.4, 0.45 placed by duality (predictor form), then the lesson's
1000-step experiment on the deployed runtime observer. State order [q1, q2, qd1, qd2].

Run:  pip install ./crates/luenberger-py && python examples/python/two_dof_observer.py
"""

import numpy as np

import luenberger

d, b, ts = 1.0, 5.0, 1e-3
Ac = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -d, 0], [0, 0, 0, -d]], dtype=float)
Bc = np.array([[0, 0], [0, 0], [b, 0], [0, b]], dtype=float)
C = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])

print(luenberger.observability(Ac, C))
plant = luenberger.c2d(Ac, Bc, C, dt=ts, method="zoh")  # a StateSpace that carries dt
Ad, Bd, _, _ = plant
design = luenberger.observer_gain(plant, [0.3, 0.35, 0.4, 0.45])  # discrete: dt comes from the model
print("L =\n", design.gain)
print("achieved poles of Ad - L C:", design.achieved_poles.real)
print(f"max relative pole error {design.max_relative_pole_error:.2e}, kappa(X) {design.eigenvector_condition:.4f}, "
      f"method {design.method}, status {design.status}, warnings {design.warnings}")

obs = luenberger.Observer(Ad, Bd, C, design.gain)
x = np.array([0.1, -0.2, 0.0, 0.0])
u = np.zeros(2)
for _ in range(1000):
    obs.update(C @ x, u)
    x = Ad @ x + Bd @ u
print("final estimation error:", x - obs.estimate())
