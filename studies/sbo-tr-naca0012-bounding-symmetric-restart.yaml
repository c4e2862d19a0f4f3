# The symmetric loop (sbo-tr-naca0012-bounding-symmetric.yaml) again with its region restarted at 0.004 c:
# it stopped at round 6 with its radius below the minimum (0.01721, -64.6 %). Its incumbent is the start,
# its samples the base dataset, its last GCNN round 1's start, in the same symmetric design space.
# Resumed, its region starts again at 0.004 c whenever it shrinks below the minimum after moving the
# incumbent, twice at most (restarts: 2), instead of ending the loop.
#   .venv/bin/python benchmarks/sbo.py sbo-tr-naca0012-bounding-symmetric-restart   (resumable)
name: sbo-tr-naca0012-bounding-symmetric-restart
study: studies/naca0012-bounding-symmetric.yaml
dataset: benchmarks/results/sbo/sbo-tr-naca0012-bounding-symmetric/state/dataset.sqlite
surrogate_config: surrogates/gcnn/configs/finetune.yaml
surrogate_init: benchmarks/results/sbo/sbo-tr-naca0012-bounding-symmetric/surrogate.pt
strategy: trust_region
trust_region: {radius: 0.004, min_radius: 0.0005, max_radius: 0.03, candidates: 2, kappa: 2.0, explore: bound, oscillating: true, restarts: 2}
initial: [naca:0012]
start: benchmarks/results/sbo/sbo-tr-naca0012-bounding-symmetric/incumbent_z.npy
rounds: 12
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000, trend_tol: 0.001}  # the dataset's stop rule
workers: 2
out: runs/sbo-tr-naca0012-bounding-symmetric-restart
