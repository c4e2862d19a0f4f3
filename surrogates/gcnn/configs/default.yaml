# The GCNN pressure surrogate (paper Appendix D): 5 blocks of 3 graph convolutions, batch norm, ELU;
# Adam at lr 5e-4 for 900 epochs. Trained on the converged Euler samples (Mach 0.85, alpha 0) of the
# shipped dataset; 20 % of the samples (by a hash of their key) are held out for the accuracy report.
# The shipped surrogate is an ensemble of two such networks that differ only in their seed (initial
# weights and batch order); it predicts their mean Cp (surrogates/gcnn/ensemble.py). On the 65 held-out
# samples: 19.8 drag counts, against 20.9 and 20.4 for its members alone.
# Reproduce the shipped checkpoint (the members side by side, 54-60 min each on one core of this 2-core
# machine; the shipped-checkpoint test checks the keys they saw):
#   aero-opt train-surrogate surrogates/gcnn/configs/default.yaml --out runs/gcnn-default --jobs 2
# (or one member per command with --member 0 / --member 1, then once without it to write model.pt)
data: data/cfd-dataset.sqlite
max_samples: 321    # the converged samples the shipped checkpoint saw (first 321 by finish time), so it stays reproducible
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
mirror: true        # at alpha 0 every sample also counts mirrored about the chord line
device: auto
threads: 1
checkpoint_every: 25
curvature: true     # turning angle and discrete curvature as two more inputs per vertex: on the validation split
                    # 23.5 against 25.7 counts without; on the 62 held-out samples of the first 285, 22.0 against 24.9
ensemble:           # one member per entry, each the settings above with these changed
  - {seed: 0}
  - {seed: 1}
