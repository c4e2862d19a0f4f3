# SBO for the flagship (Algorithm 1 with a round 0): 12 feasible random perturbations of NACA 0012 under
# the bounding constraint are simulated first (a local design of experiments), the GCNN is trained on
# the shipped dataset plus those, the bounding study is optimised, its optimum simulated, and so on.
#   aero-opt sbo studies/sbo-naca0012-bounding.yaml      (resumable; table in runs/sbo-naca0012-bounding/rounds.md)
name: sbo-naca0012-bounding
study: studies/naca0012-bounding.yaml
dataset: data/cfd-dataset.sqlite
surrogate_config: surrogates/gcnn/configs/default.yaml
initial: [naca:0012]
doe_samples: 12
doe_radius: 0.1
rounds: 1
epochs: 0
workers: 2
scheduler: null
out: runs/sbo-naca0012-bounding
