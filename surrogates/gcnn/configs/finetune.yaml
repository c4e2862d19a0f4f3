# Fine-tuning the shipped GCNN on a trust-region SBO loop's samples (studies/sbo-tr-naca0012-bounding.yaml):
# the shipped ensemble's weights (init: default; member i starts from member i) trained on the few CFD
# samples near the incumbent, at a tenth of the shipped learning rate, so that the network corrects itself
# where the optimiser is looking without forgetting the shapes it learned. The shipped networks were trained
# on the 20 c farfield template (coarse-r20): their weights carry over, their data does not (the loop's
# samples are all on the study's template). Every sample trains (no holdout: the loop scores each round's
# prediction against the CFD run that follows it).
data: data/cfd-dataset.sqlite
init: default
split: family
holdout: 0.0
validation: 0.0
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
