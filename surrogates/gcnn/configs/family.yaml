# The GCNN pressure surrogate on a split by shape family: a design-of-experiments or optimised variant
# (key naca:0012@doe3) sits on the side of its parent (naca:0012), so the 20 % test split holds only shapes
# that no training shape is a variant of. The test split is for the accuracy report only; settings are
# compared on the validation split (15 % of the remaining families, scored every 25 epochs).
# Settings as surrogates/gcnn/configs/default.yaml (curvature inputs: chosen on a validation split; an
# ensemble of two seeds, whose mean Cp the surrogate predicts).
# Train it (the members side by side, one core each):
#   aero-opt train-surrogate surrogates/gcnn/configs/family.yaml --out runs/gcnn-family --jobs 2
data: data/cfd-dataset.sqlite
max_samples: 347    # the first 347 converged samples by finish time, so the checkpoint stays reproducible
split: family
holdout: 0.2
validation: 0.15
network: gcnn
hidden: 64
blocks: 5
layers_per_block: 3
epochs: 900
batch_size: 16
lr: 0.0005
lr_final: 0.00002
w_cd: 1000.0
w_cl: 10.0
mirror: true
curvature: true
device: auto
threads: 1
checkpoint_every: 25
ensemble:
  - {seed: 0}
  - {seed: 1}
