# The plain MLP baseline (all surface coordinates -> Cp at every vertex), Adam at lr 5e-4 for 900 epochs, on
# the samples and key-hash split of the key-split GCNN comparison in docs/surrogate-tuning.md (25.7 counts
# there against the GCNN's 19.8). Not shipped; train it:
#   aero-opt train-surrogate surrogates/gcnn/configs/mlp-baseline.yaml --out runs/mlp-baseline
data: data/cfd-dataset-r20.sqlite
max_samples: 321    # the first 321 converged samples by finish time
network: mlp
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
