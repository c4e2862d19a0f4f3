# NACA 0012 with the area constraint (Eq. 25, Shoelace), Fig. 20.
name: naca0012-area
initial: naca:0012
points: 200
representation: {model: default, template: coarse}
surrogate: {name: gcnn, options: {checkpoint: default}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: area, weight: 10000.0, params: {ratio: 1.0}}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
verify: none
out: runs/studies/naca0012-area
seed: 0
