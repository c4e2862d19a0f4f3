# Low-speed viscous design with the NeuralFoil surrogate: Clark Y at Re 1e6, alpha 2 deg,
# minimum drag at no less lift and no less area, trailing edge at least 0.5 % thick at 0.98 c.
name: clarky-neuralfoil-lift
initial: uiuc:clarky
points: 200
representation: {model: default, template: coarse}
surrogate: {name: neuralfoil, options: {model_size: xlarge}}
conditions: {mach: 0.0, alpha: 2.0, reynolds: 1.0e+6}
objective: cd
constraints:
  - {name: lift, weight: 100.0, params: {min: 0.6}}
  - {name: area, weight: 10000.0}
  - {name: trailing_edge_thickness, weight: 10000.0, params: {min: 0.005}}
optimizer: {algorithm: LD_SLSQP, max_iter: 150}
verify: none
out: runs/studies/clarky-neuralfoil-lift
seed: 0
