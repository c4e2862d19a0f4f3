# Trust-region SBO for ADODG case 1 with symmetry (studies/naca0012-bounding-symmetry-bumps.yaml: contains
# NACA 0012, both sides mirrored), in the flagship's design space. It goes on from the area + symmetry loop
# (sbo-tr-naca0012-area-symmetry.yaml): its samples (which hold the bounding loop's) are the base dataset and its
# last fine-tuned GCNN is round 1's start; the start is the bounding loop's incumbent, which contains NACA 0012
# but whose sides differ by up to 3.6e-3 c, so round 0 projects it onto both constraints and runs that shape.
# The reduction is measured from NACA 0012.
#   .venv/bin/python benchmarks/sbo.py sbo-tr-naca0012-bounding-symmetry   (resumable)
name: sbo-tr-naca0012-bounding-symmetry
study: studies/naca0012-bounding-symmetry-bumps.yaml
dataset: benchmarks/results/sbo/sbo-tr-naca0012-area-symmetry/state/dataset.sqlite
surrogate_config: surrogates/gcnn/configs/finetune.yaml
surrogate_init: benchmarks/results/sbo/sbo-tr-naca0012-area-symmetry/surrogate.pt
strategy: trust_region
trust_region: {radius: 0.006, min_radius: 0.0005, max_radius: 0.03, candidates: 2, kappa: 2.0, oscillating: true}
initial: [naca:0012]
start: benchmarks/results/sbo/sbo-tr-naca0012-bounding-bumps/incumbent_z.npy
rounds: 12
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000, trend_tol: 0.001}  # the dataset's stop rule
workers: 2
out: runs/sbo-tr-naca0012-bounding-symmetry
