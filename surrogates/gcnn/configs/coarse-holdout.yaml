# The shipped GCNN ensemble fine-tuned on the coarse template's own CFD dataset (data/cfd-dataset.sqlite,
# farfield 100 c) as coarse.yaml does, but with a test split fixed by shape family, to score it: 20 % of the
# families (a variant with its parent, split_version 2) are held out, 15 % of the rest validate. A held-out
# family that the initial weights (default.pt, trained on the 20 c dataset) trained or chose settings on
# trains instead, so the test families are new to every weight. Limit cycles train at their mean Cd.
#   aero-opt train-surrogate surrogates/gcnn/configs/coarse-holdout.yaml --out runs/gcnn-coarse-holdout --jobs 2
#   .venv/bin/python benchmarks/surrogate_accuracy.py --model runs/gcnn-coarse-holdout/model.pt \
#       --data data/cfd-dataset.sqlite --out benchmarks/results/surrogate_accuracy_coarse
data: data/cfd-dataset.sqlite
init: default
split: family
holdout: 0.2
validation: 0.15
oscillating: true
max_samples: 137   # the first 137 settled samples by finish time (converged and limit cycles), so the scored model stays reproducible
network: gcnn
hidden: 64
blocks: 5
layers_per_block: 3
curvature: true
epochs: 150
batch_size: 8
lr: 0.00005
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
