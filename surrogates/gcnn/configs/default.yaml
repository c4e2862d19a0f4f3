# The shipped GCNN pressure surrogate (weights/default.pt; paper Appendix D): 5 blocks of 3 graph
# convolutions, batch norm, ELU, Adam at lr 5e-4 for 900 epochs, on the converged Euler samples (Mach 0.85,
# alpha 0) of the shipped dataset. An ensemble of two such networks that differ only in their seed; the
# surrogate predicts their mean Cp (surrogates/gcnn/ensemble.py).
# The split is by shape family: a design-of-experiments or optimised variant (key naca:0012@doe3) sits on
# the side of its parent (naca:0012), so the 20 % test split holds only shapes no training shape is a variant
# of. The test split is for the accuracy report only (benchmarks/surrogate_accuracy.py); settings are compared
# on the validation split (15 % of the other families, scored every 25 epochs): there the ensemble scored
# 17.0 counts against 16.4 and 19.0 for its members, below their mean (17.7).
# Reproduce it (the members side by side, one core each, about an hour on this 2-core machine):
#   aero-opt train-surrogate surrogates/gcnn/configs/default.yaml --out runs/gcnn-default --jobs 2
data: data/cfd-dataset-r20.sqlite
max_samples: 347    # the first 347 converged samples by finish time, so the checkpoint stays reproducible
split: family
split_version: 1    # the families as default.pt was split (a parent's key hashed with its flow conditions,
                    # apart from its variants; none of its 13 multi-member families fell apart): 2, the
                    # default, names a family by its airfoil alone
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
curvature: true     # turning angle and discrete curvature as two more inputs per vertex: on a validation
                    # split 23.5 against 25.7 counts without (docs/surrogate-tuning.md)
device: auto
threads: 1
checkpoint_every: 25
ensemble:
  - {seed: 0}
  - {seed: 1}
