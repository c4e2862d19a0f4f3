# The bounding study with nlopt's MMA: the optimizer line differs from naca0012-bounding.yaml, and the
# bounding constraint is MMA's own inequality constraint (mode: native) instead of a penalty.
name: naca0012-bounding-mma
initial: naca:0012
points: 200
representation: {model: default, template: coarse}
surrogate: {name: gcnn, options: {checkpoint: default}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: native}
optimizer: {algorithm: LD_MMA, max_iter: 300}
starts: {doe: bumps, samples: 12, height: 0.03, centres: [0.5, 0.95]}
verify: {solver: openfoam}
out: runs/studies/naca0012-bounding-mma
seed: 0
