# The bounding study with nlopt's MMA: only the optimizer line differs from naca0012-bounding.yaml.
# mode: auto makes the bounding constraint MMA's own inequality constraint here (a penalty for Adam).
name: naca0012-bounding-mma
initial: naca:0012
points: 200
representation: {model: default, template: coarse}
surrogate: {name: gcnn, options: {checkpoint: default}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: auto}
optimizer: {algorithm: LD_MMA, max_iter: 300}
starts: {doe: bumps, samples: 12, height: 0.03, centres: [0.5, 0.95]}
verify: {solver: openfoam}
out: runs/studies/naca0012-bounding-mma
seed: 0
