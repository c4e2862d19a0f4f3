# SBO for ADODG case 1 (Algorithm 1 with a round 0): a local design of experiments of 12 thickened
# NACA 0012 variants (one or two Hicks-Henne bumps up to 0.03 c each, centred aft of mid-chord,
# encoded and projected into the bounding constraint's feasible set) is simulated first; the GCNN is
# trained on the shipped dataset plus those; the bounding study is optimised, its optimum simulated,
# and so on.
# Why aft bumps (benchmarks/results/containing_bumps.md): on NACA 0012 they lower the Euler Cd
# (a 0.025 c bump at x = 0.85: -28.7 %) while the shipped GCNN predicts the opposite trend; random
# latent perturbations (`doe: latent`) gave only shapes with a higher Cd, and bumps anywhere on the
# chord (centres 0.2-0.95) mostly raised it (4 of 5 DOE samples of a first trial).
#   aero-opt sbo studies/sbo-naca0012-bounding.yaml      (resumable; table in runs/sbo-naca0012-bounding/rounds.md)
name: sbo-naca0012-bounding
study: studies/naca0012-bounding-latent.yaml
dataset: data/cfd-dataset.sqlite
surrogate_config: surrogates/gcnn/configs/default.yaml
initial: [naca:0012]
doe: bumps
doe_samples: 12
doe_height: 0.03
doe_centres: [0.5, 0.95]
rounds: 2
epochs: 600
workers: 2
scheduler: null
out: runs/sbo-naca0012-bounding
