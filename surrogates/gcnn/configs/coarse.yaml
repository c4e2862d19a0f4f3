# The shipped GCNN ensemble fine-tuned on the coarse template's own CFD dataset (data/cfd-dataset.sqlite,
# 100 c farfield): the shipped networks learned their pressures on the 20 c farfield template (coarse-r20),
# whose Cd sits a few counts off the coarse template's, and never saw a drag-minimised airfoil below Cd
# 0.0086. This dataset holds the bounding batch's first-round optima (UIUC designs at Cd 0.024-0.026 that the
# shipped networks put at 0.0001-0.006), so a study over the batch's airfoils with this surrogate is a second
# SBO round. Limit cycles train at their mean Cd (most drag-minimised shapes end in one). Every sample trains:
# a family holdout of this 114-run store keeps 4 converged runs, too few to score anything; the surrogate is
# scored instead where it matters, on the second round's optima, new shapes run with OpenFOAM after it predicted them.
data: data/cfd-dataset.sqlite
init: default
split: family
holdout: 0.0
validation: 0.0
oscillating: true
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
