# NACA 0012 with the maximum-thickness constraint (Eq. 24, cubic splines), Fig. 20.
name: naca0012-max-thickness
initial: naca:0012
points: 200
representation: {model: default, template: coarse}
surrogate: {name: gcnn, options: {checkpoint: default}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: max_thickness, weight: 10000.0, params: {ratio: 1.0}}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
verify: none
out: runs/studies/naca0012-max-thickness
seed: 0
