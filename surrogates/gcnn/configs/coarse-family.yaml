# The GCNN for the coarse template's CFD dataset (data/cfd-dataset.sqlite, farfield 100 c), scored on a test
# split fixed by shape family: 20 % of the families (a variant with its parent, split_version 2) are held
# out, 15 % of the rest validate. It starts from r20-family.pt, trained on the 20 c store with the same
# family split (r20-family.yaml: families are hashed by name, so the same ones are held out of both
# stores), so no weight has trained on a test family. Limit cycles train at their mean Cd.
# Fine-tuning settings chosen on the validation split (docs/surrogate-tuning.md): lr 2e-4 on a cosine to 5e-6
# over 300 epochs, against coarse.yaml's 5e-5 over 150 and training from random weights on this store alone.
# Shipped as surrogates/gcnn/weights/coarse-family.pt (the run's model.pt, copied):
#   aero-opt train-surrogate surrogates/gcnn/configs/coarse-family.yaml --out runs/gcnn-coarse-family --jobs 2
#   .venv/bin/python benchmarks/surrogate_accuracy.py --model surrogates/gcnn/weights/coarse-family.pt \
#       --data data/cfd-dataset.sqlite --out benchmarks/results/surrogate_accuracy_coarse \
#       --baseline surrogates/gcnn/weights/r20-family.pt
data: data/cfd-dataset.sqlite
init: surrogates/gcnn/weights/r20-family.pt
split: family
split_version: 2
holdout: 0.2
validation: 0.15
oscillating: true
max_samples: 169   # the first 169 settled samples by finish time (converged and limit cycles), so the scored model stays reproducible
network: gcnn
hidden: 64
blocks: 5
layers_per_block: 3
curvature: true
epochs: 300
batch_size: 8
lr: 0.0002
lr_final: 0.000005
w_cd: 1000.0
w_cl: 10.0
mirror: true
device: auto
threads: 1
checkpoint_every: 25
ensemble:
  - {seed: 0}
  - {seed: 1}
