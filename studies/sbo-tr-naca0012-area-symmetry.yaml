# Trust-region SBO for one of the paper's constraint studies: NACA 0012 drag at Mach 0.85, alpha 0, with
# the area held at NACA 0012's and the shape kept symmetric (Eq. 26, Fig. 21):
# studies/naca0012-area-symmetry.yaml run through the loop of sbo-tr-naca0012-bounding.yaml (same region, design
# of experiments and stop rule), so its optimum is verified by OpenFOAM round by round.
#   aero-opt sbo studies/sbo-tr-naca0012-area-symmetry.yaml   (resumable; runs/sbo-tr-naca0012-area-symmetry/rounds.md, rounds.png)
# oscillating: true: limit cycles count at their mean Cd (as in sbo-tr-naca0012-bounding-bumps.yaml, whose
# best shapes near the optimum were limit cycles).
name: sbo-tr-naca0012-area-symmetry
study: studies/naca0012-area-symmetry.yaml
dataset: data/cfd-dataset.sqlite
surrogate_config: surrogates/gcnn/configs/finetune.yaml
strategy: trust_region
trust_region: {radius: 0.006, min_radius: 0.0005, max_radius: 0.03, candidates: 2, kappa: 2.0, oscillating: true}
initial: [naca:0012]
doe: bumps
doe_samples: 4
doe_height: 0.03
doe_centres: [0.5, 0.95]
rounds: 12
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000, trend_tol: 0.001}  # the dataset's stop rule
workers: 2
out: runs/sbo-tr-naca0012-area-symmetry
