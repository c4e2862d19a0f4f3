# ADODG case 1 (bounding constraint, the whole true NACA 0012 inside) on the flagship's design space with
# two more bump sets stacked on it: three narrow bumps per side at the leading edge (centres 0.005-0.03
# x/c) and three at the trailing edge (0.96-0.99 x/c), where the flagship's ten bumps (0.05-0.95) reach
# least: the trust-region loop's incumbent thickens the nose (+0.008 c at 0.02 c) and closes steeply
# behind 0.9 c, with a second shock at 0.95 c. A design of the flagship's space (its 276 numbers) starts
# here with the added 12 coefficients at 0.
#   aero-opt run studies/naca0012-bounding-edge-bumps.yaml
name: naca0012-bounding-edge-bumps
initial: naca:0012
points: 200
representation:
  model: broad
  template: coarse
  bumps:
    - {count: 10, centres: [0.05, 0.95], scale: 0.02}
    - {count: 3, centres: [0.005, 0.03], scale: 0.01}
    - {count: 3, centres: [0.96, 0.99], scale: 0.01}
surrogate: {name: gcnn, options: {checkpoint: benchmarks/results/sbo/sbo-tr-naca0012-bounding-symmetry/surrogate.pt}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: auto, params: {contain: true}}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
starts: {from: benchmarks/results/sbo/sbo-tr-naca0012-bounding-bumps/incumbent_z.npy, region: 0}
verify: {solver: openfoam, controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000}}
out: runs/studies/naca0012-bounding-edge-bumps
seed: 0
