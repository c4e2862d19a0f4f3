# Trust-region SBO for ADODG case 1 in the paper's design space (naca0012-bounding-latent.yaml): from
# NACA 0012 alone, each round fine-tunes the GCNN on the loop's CFD samples (round 1 from the shipped
# weights), optimises it with the bounding constraint inside a region of surface displacement around the
# incumbent, simulates the optimum and the optimum of
# the optimistic bound (mean - 2 x the two members' spread: a good shape the members disagree on), and
# grows the region when CFD confirms the predicted gain, shrinks it when it does not. A design of
# experiments of 4 containing bump variants gives the first fine-tuning its neighbourhood.
#   aero-opt sbo studies/sbo-tr-naca0012-bounding.yaml   (resumable; runs/sbo-tr-naca0012-bounding/rounds.md, rounds.png)
name: sbo-tr-naca0012-bounding
study: studies/naca0012-bounding-latent.yaml
dataset: data/cfd-dataset.sqlite
surrogate_config: surrogates/gcnn/configs/finetune.yaml
strategy: trust_region
trust_region: {radius: 0.006, min_radius: 0.0005, max_radius: 0.03, candidates: 2, kappa: 2.0}
initial: [naca:0012]
doe: bumps
doe_samples: 4
doe_height: 0.03
doe_centres: [0.5, 0.95]
rounds: 12
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000}
workers: 2
out: runs/sbo-tr-naca0012-bounding
