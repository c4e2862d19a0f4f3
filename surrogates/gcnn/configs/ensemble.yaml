# An ensemble of two GCNNs on the same samples: the shipped settings without and with the curvature inputs
# (surrogates/gcnn/ensemble.py; the surrogate predicts the members' mean Cp). On the 62 held-out samples of the
# first 285 converged it scored 22.1 counts, no better than its curvature member alone (22.0); the shipped
# default is now an ensemble of two seeds (docs/surrogate-tuning.md). Train the members side by side:
#   aero-opt train-surrogate surrogates/gcnn/configs/ensemble.yaml --out runs/ens --member 0 &
#   aero-opt train-surrogate surrogates/gcnn/configs/ensemble.yaml --out runs/ens --member 1
#   aero-opt train-surrogate surrogates/gcnn/configs/ensemble.yaml --out runs/ens   # writes runs/ens/model.pt
data: data/cfd-dataset-r20.sqlite
max_samples: 285
network: gcnn
hidden: 64
blocks: 5
layers_per_block: 3
epochs: 900
batch_size: 16
lr: 0.0005
lr_final: 0.00002   # cosine decay to 2e-5 (the paper keeps 5e-4): measured on 28 samples, the training Cd error
                    # at epoch 527 fell from about 120 to 29 drag counts
w_cd: 1000.0
w_cl: 10.0
holdout: 0.2
split: key          # each sample hashed on its own (the split this checkpoint was trained with)
split_version: 1    # as the checkpoint records it (the version names families; a key split has none)
mirror: true        # at alpha 0 every sample also counts mirrored about the chord line
seed: 0
device: auto
threads: 1
checkpoint_every: 25
ensemble:
  - {}
  - {curvature: true}
