# ADODG case 1 (bounding constraint, the whole true NACA 0012 inside) on the flagship's design space made
# symmetric (representation.symmetric: every design is the mean of its two sides mirrored): at alpha 0 the
# case is symmetric, and the flagship optimum's two sides averaged ran at 0.01844 in OpenFOAM against its own
# 0.01941 (benchmarks/results/containing_reach.md). The same latent code, bump sets and GCNN as the flagship;
# its design vector starts here as the symmetric mean of its shape. Its own SBO loop is
# sbo-tr-naca0012-bounding-symmetric.yaml.
#   aero-opt run studies/naca0012-bounding-symmetric.yaml
name: naca0012-bounding-symmetric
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
surrogate: {name: gcnn, options: {checkpoint: benchmarks/results/sbo/sbo-tr-naca0012-bounding-edge-bumps/surrogate.pt}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: auto, params: {contain: true}}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
starts: {from: benchmarks/results/sbo/sbo-tr-naca0012-bounding-edge-bumps/incumbent_z.npy, region: 0}
verify: {solver: openfoam, controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000}}
out: runs/studies/naca0012-bounding-symmetric
seed: 0
