# SBO for the flagship (Algorithm 1 with a round 0): a local design of experiments of 12 thickened
# NACA 0012 variants (one or two Hicks-Henne bumps up to 0.04 c each, encoded and projected into the
# bounding constraint's feasible set) is simulated first; the GCNN is trained on the shipped dataset
# plus those; the bounding study is optimised, its optimum simulated, and so on.
# Measured before this DOE: aft bumps on NACA 0012 lower the Euler Cd (a 0.025 c bump at x = 0.85:
# -28.7 %), while the shipped GCNN predicted the opposite trend, and random latent perturbations
# (the `latent` DOE) gave only shapes with a higher Cd.
#   aero-opt sbo studies/sbo-naca0012-bounding.yaml      (resumable; table in runs/sbo-naca0012-bounding/rounds.md)
name: sbo-naca0012-bounding
study: studies/naca0012-bounding.yaml
dataset: data/cfd-dataset.sqlite
surrogate_config: surrogates/gcnn/configs/default.yaml
initial: [naca:0012]
doe: bumps
doe_samples: 12
doe_height: 0.04
rounds: 2
epochs: 450
workers: 2
scheduler: null
out: runs/sbo-naca0012-bounding
