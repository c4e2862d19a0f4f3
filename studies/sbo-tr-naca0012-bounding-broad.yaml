# Trust-region SBO for ADODG case 1 on the latent space trained on broad shapes: sbo-tr-naca0012-bounding.yaml
# with its study on `representation: {model: broad}` (studies/naca0012-bounding-broad.yaml); the region, the
# design of experiments and the stop rule are the same, so the two rounds.md files compare the latent spaces.
#   aero-opt sbo studies/sbo-tr-naca0012-bounding-broad.yaml   (resumable; runs/sbo-tr-naca0012-bounding-broad/rounds.md, rounds.png)
name: sbo-tr-naca0012-bounding-broad
study: studies/naca0012-bounding-broad.yaml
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
out: runs/sbo-tr-naca0012-bounding-broad
