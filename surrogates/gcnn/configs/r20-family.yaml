# Pretraining for a family-scored fine-tune on the 100 c store: the GCNN on the 20 c dataset with the test
# split fixed by shape family, version 2 (a family is its airfoil alone, variants go with their parent).
# The families are hashed by name, so the same 20 % of families are held out of this store and of
# data/cfd-dataset.sqlite, and the same 15 % of the rest validate: a fine-tune from these weights on the
# 100 c store (coarse-family.yaml) is scored on families no weight has trained on.
# Otherwise default.yaml's settings, at half its epochs (450; the cosine schedule ends at the same rate).
#   aero-opt train-surrogate surrogates/gcnn/configs/r20-family.yaml --out runs/gcnn-r20-family
data: data/cfd-dataset-r20.sqlite
max_samples: 347    # the first 347 converged samples by finish time (all the 20 c store holds)
split: family
split_version: 2
holdout: 0.2
validation: 0.15
network: gcnn
hidden: 64
blocks: 5
layers_per_block: 3
epochs: 450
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
seed: 0
