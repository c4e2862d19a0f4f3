# NACA 0012 drag minimisation without constraints (paper Sec. IV.D.1, Fig. 19).
name: naca0012-unconstrained
initial: naca:0012
points: 200
representation: {model: default, template: coarse}
surrogate: {name: gcnn, options: {checkpoint: default}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints: []
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
verify: {solver: openfoam}
out: runs/studies/naca0012-unconstrained
seed: 0
