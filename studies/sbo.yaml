# Surrogate-based optimisation (paper Appendix D, Algorithm 1): train the GCNN on the CFD dataset,
# optimise from these airfoils with the unconstrained study's settings, run OpenFOAM on the optimised
# shapes, add them to (a copy of) the dataset, retrain and optimise again.
#   aero-opt sbo studies/sbo.yaml      (resumable; each round's table in runs/sbo/rounds.md)
name: sbo
study: studies/naca0012-bounding-latent.yaml
dataset: data/cfd-dataset.sqlite
surrogate_config: surrogates/gcnn/configs/default.yaml
initial: [naca:0012, naca:2412, naca:4415, uiuc:clarky, uiuc:rae2822, uiuc:e387]
rounds: 2
epochs: 300
workers: 2
scheduler: null
out: runs/sbo
