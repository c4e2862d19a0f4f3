# The flagship with nlopt's MMA: only the optimizer line differs from naca0012-bounding.yaml.
# mode: auto makes the bounding constraint MMA's own inequality constraint here (a penalty for Adam).
name: naca0012-bounding-mma
initial: naca:0012
points: 200
representation:
  model: broad
  template: coarse
  symmetric: true
  bumps:
    - {count: 10, centres: [0.05, 0.95], scale: 0.02}
    - {count: 3, centres: [0.005, 0.03], scale: 0.01}
    - {count: 3, centres: [0.96, 0.99], scale: 0.01}
surrogate: {name: gcnn, options: {checkpoint: benchmarks/results/sbo/sbo-tr-naca0012-bounding-symmetric-restart/surrogate.pt}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: auto, params: {contain: true}}
optimizer: {algorithm: LD_MMA, max_iter: 300}
starts: {from: benchmarks/results/sbo/sbo-tr-naca0012-bounding-symmetric-restart/incumbent_z.npy, region: 0}
verify: {solver: openfoam, controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000}}
out: runs/studies/naca0012-bounding-mma
seed: 0
