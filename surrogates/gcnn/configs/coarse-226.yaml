# The GCNN for the coarse template's CFD dataset (data/cfd-dataset.sqlite, farfield 100 c) with the thick shapes
# of thick-bumps.yaml: coarse-grown.yaml's fine-tune (from r20-family.pt, 300 epochs, lr 2e-4 on a cosine to 5e-6,
# batch 8, Cd weight 1e4) on the first 226 settled samples, the training samples below Cd 0.01 drawn three times
# an epoch (low_drag), chosen on the validation split against the same config without it (docs/surrogate-tuning.md).
# The test split is fixed by shape family as in coarse-family.yaml (split_version 2: the same families are held
# out), so no weight has trained on a test family. Limit cycles train at their mean Cd.
# Shipped as surrogates/gcnn/weights/coarse-226.pt (the run's model.pt, copied):
#   aero-opt train-surrogate surrogates/gcnn/configs/coarse-226.yaml --out runs/gcnn-coarse-226 --jobs 2
#   .venv/bin/python benchmarks/surrogate_accuracy.py --model surrogates/gcnn/weights/coarse-226.pt \
#       --data data/cfd-dataset.sqlite --out benchmarks/results/surrogate_accuracy_coarse \
#       --baseline surrogates/gcnn/weights/coarse-grown.pt --baseline surrogates/gcnn/weights/coarse-family.pt
data: data/cfd-dataset.sqlite
init: surrogates/gcnn/weights/r20-family.pt
split: family
split_version: 2
holdout: 0.2
validation: 0.15
oscillating: true
max_samples: 226   # the first 226 settled samples by finish time (converged and limit cycles), so the scored model stays reproducible
network: gcnn
hidden: 64
blocks: 5
layers_per_block: 3
curvature: true
epochs: 300
batch_size: 8
lr: 0.0002
lr_final: 0.000005
w_cd: 10000.0
w_cl: 10.0
low_drag: 0.01     # the training samples below Cd 0.01 ...
low_drag_repeat: 3 # ... appear three times an epoch
mirror: true
device: auto
threads: 1
checkpoint_every: 25
ensemble:
  - {seed: 0}
  - {seed: 1}
