# Trust-region SBO for ADODG case 1 in the flagship's design space made symmetric
# (studies/naca0012-bounding-symmetric.yaml). It goes on from the edge-bumps loop
# (sbo-tr-naca0012-bounding-edge-bumps.yaml, which stopped at -60.2 % with its radius below the minimum):
# its incumbent is the start (here made symmetric, so round 0 runs the mean of its sides), its samples
# are the base dataset and its last GCNN is round 1's start. The region starts again at 0.006 c.
#   .venv/bin/python benchmarks/sbo.py sbo-tr-naca0012-bounding-symmetric   (resumable)
name: sbo-tr-naca0012-bounding-symmetric
study: studies/naca0012-bounding-symmetric.yaml
dataset: benchmarks/results/sbo/sbo-tr-naca0012-bounding-edge-bumps/state/dataset.sqlite
surrogate_config: surrogates/gcnn/configs/finetune.yaml
surrogate_init: benchmarks/results/sbo/sbo-tr-naca0012-bounding-edge-bumps/surrogate.pt
strategy: trust_region
trust_region: {radius: 0.006, min_radius: 0.0005, max_radius: 0.03, candidates: 2, kappa: 2.0, explore: bound, oscillating: true}
initial: [naca:0012]
start: benchmarks/results/sbo/sbo-tr-naca0012-bounding-edge-bumps/incumbent_z.npy
rounds: 12
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000, trend_tol: 0.001}  # the dataset's stop rule
workers: 2
out: runs/sbo-tr-naca0012-bounding-symmetric
