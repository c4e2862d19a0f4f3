# Auto-decoder trained on broad shapes on the `coarse` template, the template studies decode on: the shapes of
# broad.yaml (the 1,000 NACA 4/5-digit profiles, the UIUC database less its 50 test airfoils, 2,000 smooth
# variants), less 40 UIUC validation airfoils (aero_opt.airfoils.dataset.uiuc_validation_airfoils) that
# settings are chosen on, never the test list.
# Why these settings (benchmarks/decoder_pilots.py -> benchmarks/results/decoder_pilots.md: 1,000 of these shapes,
# 6 epochs, scored on 16 UIUC airfoils outside the pilots' training set and the test list):
# - coarse, not default: an epoch costs 0.09 s a shape on one core against 0.18 s, and studies decode here.
# - hidden 64, not 128: 128 lowered the final L_dist by 22 % (1.08e-4 against 1.39e-4) and the held-out median
#   max surface error from 5.3e-3 to 4.8e-3 c, but costs 2.2x per epoch and about 1.5x per encode; the loss
#   still fell by 30 % an epoch at the end, so epochs buy more than width.
# - z_every_layer and fourier 6 (the code enters every graph convolution; sines and cosines of 6 octaves of the
#   coordinates beside them): against the paper's network in the same pilot run, the final L_dist 8.0e-5 against
#   1.39e-4, the training codes' mean max distance 1.04e-2 c against 1.36e-2, the held-out airfoils' mean distance
#   2.8e-3 c against 5.9e-3 and their median max 4.4e-3 against 5.3e-3, for 1.18x the time per epoch. The code
#   in every layer alone gives the lowest held-out median max (3.2e-3 c) but fits the training codes worse.
# - 30 epochs (broad.yaml: 20): broad.pt underfits its own training shapes (on 4 of its UIUC training airfoils
#   the trained code's surface is 1.0-2.2e-3 c off on average, 3.3-7.0e-4 c after re-encoding them from 600
#   points: no closer than unseen airfoils), and each code moves only once an epoch; 30 epochs are about 6 h on
#   one core here.
# - lr_codes 0.01: 0.05 raised the final L_dist from 1.39e-4 to 3.5e-4.
# - the codes in the network's Adam (code_optimizer: adam, the paper's): under SparseAdam (sparse_adam, lr 0.03 or
#   0.1), which moves a code only in its own batch, the training codes fit worse (mean max 1.7-1.8e-2 c against
#   1.4e-2) and the held-out airfoils no better as a whole (median max 5.4 and 4.3e-3 c against 5.3e-3, mean
#   6.3 and 6.2e-3 against 5.9e-3).
# Train (resumable from OUT/latest.pt; about 5,060 shapes, epochs of 8-13 min on one core beside other jobs):
#   aero-opt train aero_opt/representation/configs/broad-coarse.yaml --out runs/train-broad-coarse
template: coarse
latent_dim: 256
hidden: 64
layers: 4
z_every_layer: true
fourier: 6
n_train: 1000
n_test: 100
uiuc: -1
perturbed: 2000
uiuc_validation: 40
n_points: 600
epochs: 30
batch_size: 5
lr_net: 0.0005
lr_codes: 0.01
code_init_std: 0.1
w_dist: 3000.0
w_reg: 10.0
w_dec: 0.001
w_z: 0.0001
use_reg: true
seed: 0
device: auto
lr_final_ratio: 0.05
threads: 1
