# Trust-region SBO for ADODG case 1 on the flagship's design space plus leading- and trailing-edge bumps
# (studies/naca0012-bounding-edge-bumps.yaml). It goes on from the flagship's loop
# (sbo-tr-naca0012-bounding-bumps.yaml, which ended at -59.2 % with its radius at 0.00075 c): its incumbent
# is the start (the edge bumps at 0), the bounding + symmetry loop's samples (which hold the bounding,
# area + symmetry and bounding + symmetry loops') are the base dataset, and that loop's last GCNN is
# round 1's start. The region starts again at 0.006 c.
#   .venv/bin/python benchmarks/sbo.py sbo-tr-naca0012-bounding-edge-bumps   (resumable)
name: sbo-tr-naca0012-bounding-edge-bumps
study: studies/naca0012-bounding-edge-bumps.yaml
dataset: benchmarks/results/sbo/sbo-tr-naca0012-bounding-symmetry/state/dataset.sqlite
surrogate_config: surrogates/gcnn/configs/finetune.yaml
surrogate_init: benchmarks/results/sbo/sbo-tr-naca0012-bounding-symmetry/surrogate.pt
strategy: trust_region
trust_region: {radius: 0.006, min_radius: 0.0005, max_radius: 0.03, candidates: 2, kappa: 2.0, explore: bound, oscillating: true}
initial: [naca:0012]
start: benchmarks/results/sbo/sbo-tr-naca0012-bounding-bumps/incumbent_z.npy
rounds: 12
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000, trend_tol: 0.001}  # the dataset's stop rule
workers: 2
out: runs/sbo-tr-naca0012-bounding-edge-bumps
